#!/usr/bin/env python3
"""The derivatives learning needs: one downward pass, or the Gradient semiring.

Why: LFI needs, per example, the derivative of the weighted count by every
parameter.  doorlog takes them from one upward and one downward pass over the
flat circuit (``FlatCircuit.marginals_batch``: the posterior marginal of every
variable, which gives ``d Z / d p = Z (m / p - (1 - m) / (1 - p))``), not from
the :class:`~doorlog.kc.semiring.Gradient` semiring, which carries one
derivative per parameter through every node (forward mode).  This script
measures both on the gen.py families' query circuits, for every probabilistic
fact as a parameter, checks that they agree, and prints the ratio.

    python3 benchmarks/bench_gradient.py                       # default families
    python3 benchmarks/bench_gradient.py --family ladder --sizes 10 20 --rows 500
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
from doorlog import Program  # noqa: E402
from doorlog.batch import BatchQuery  # noqa: E402
from doorlog.kc.semiring import Gradient  # noqa: E402

DEFAULT_GEN = ROOT.parent / "shared" / "bench" / "gen.py"
SIZES = {"ladder": [10, 20, 40], "smokers": [10, 14], "grid": [3, 4], "nb": [6]}


def circuit_of(path: Path):
    """The flat circuit of the program's first query, and that query's root name."""
    program = Program.from_file(path)
    query = next(iter(program.query()))  # the first answer of the program's queries
    batch = BatchQuery(program, [query], [], knowledge="bdd")
    return batch.circuit, "q0"


def median_seconds(run, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def measure(path: Path, rows: int, repeat: int) -> dict[str, object]:
    circuit, root = circuit_of(path)
    flat, formula = circuit.flat, circuit.formula
    grouped = {v for group in formula.groups for v in group}
    params = [v for v in range(formula.variable_count) if v not in grouped]
    rng = np.random.default_rng(1)
    base = np.array([w[1] for w in formula.weights])
    w_true = np.clip(base + rng.uniform(-0.05, 0.05, (rows, len(base))), 0.01, 0.99)
    w_true[:, list(grouped)] = base[list(grouped)]
    w_false = 1 - w_true
    w_false[:, list(grouped)] = [formula.weights[v][0] for v in grouped]
    semiring = Gradient({v: (-1.0, 1.0) for v in params})

    def reverse():
        return flat.marginals_batch(w_true, w_false, root=root)

    def forward():
        return flat.evaluate(semiring, w_true, w_false, roots=[root])

    log_z, marginals = reverse()
    values = forward()[:, 0]
    z, derivatives = values[:, 0], values[:, 1:]
    m, p = marginals[:, params], w_true[:, params]
    expected = np.exp(log_z)[:, None] * (m / p - (1 - m) / (1 - p))
    agree = np.allclose(derivatives, expected, rtol=1e-6, atol=1e-12) and np.allclose(
        z, np.exp(log_z), rtol=1e-9)
    size = circuit.size()
    return {"nodes": size.nodes, "params": len(params), "agree": agree,
            "reverse": median_seconds(reverse, repeat), "forward": median_seconds(forward, repeat)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--sizes", nargs="+", type=int)
    parser.add_argument("--rows", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--gen", type=Path, default=DEFAULT_GEN)
    args = parser.parse_args(argv)
    print(f"| family | size | circuit nodes | parameters | downward pass s | Gradient "
          f"semiring s | ratio | agree |   ({args.rows} weight rows, median of {args.repeat})")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="doorlog-bench-gradient-") as tmp:
        for family in args.family:
            for size in args.sizes or SIZES[family]:
                subprocess.run([sys.executable, str(args.gen), tmp, family, str(size)],
                               check=True, capture_output=True)
                r = measure(Path(tmp) / f"{family}_{size}.pl", args.rows, args.repeat)
                print(f"| {family} | {size} | {r['nodes']:,} | {r['params']} | "
                      f"{r['reverse']:.4f} | {r['forward']:.4f} | "
                      f"{r['forward'] / r['reverse']:.1f}x | {'yes' if r['agree'] else 'NO'} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
