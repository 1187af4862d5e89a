#!/usr/bin/env python3
"""A long acyclic chain over one small cycle: the BDD elimination's worst known case.

Why: ``c(N)`` depends on ``c(N-1)`` and on a fact ``p(N)``, and ``c(0)`` on
an atom of a two-atom cycle, so the whole chain joins the cycle's system of
equations (``kc.bdd_compiler.compilation_units``).  Eliminated from one end, each
link's equation grows by one, about n^2/2 nodes; this case guards the
elimination order of ``kc.fixpoint`` (see benchmarks/README.md
for the figures it is measured against).  The answer is known in closed
form, ``0.3 * 0.9 ** (n - 1)``, and is checked.

Each size runs in a fresh process (wall time and peak memory of the whole
process, start-up included) that also reports the BDD nodes built.

    python3 benchmarks/bench_chain.py                    # links 300, 1000, 3000
    python3 benchmarks/bench_chain.py --sizes 3000 --repeat 3
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_inference import compile_bytecode, measure  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SIZES = [300, 1000, 3000]


def chain_program(n: int) -> str:
    """The chain of ``n`` links over the cycle ``e(a, b)``, ``e(b, a)``."""
    return "\n".join([
        "0.5::e(a,b). 0.5::e(b,a). 0.3::s(a).",
        "r(X) :- s(X).",
        "r(X) :- e(X,Y), r(Y).",
        "c(0) :- r(a).",
        *(f"0.9::p({i})." for i in range(1, n)),
        "c(N) :- N > 0, M is N - 1, c(M), p(N).",
        f"query(c({n - 1})).",
    ]) + "\n"


def child(path: str) -> None:
    """In the child process: the query's answer and the BDD nodes built, as JSON."""
    from doorlog import Program
    from doorlog.compilation import Portfolio

    built: list[int] = []

    class Recording(Portfolio):
        def compile(self, *args, **kwargs):
            circuit = super().compile(*args, **kwargs)
            built.append(circuit.bdd.stats()["nodes"])
            return circuit

    answers = Program.from_file(path).query(portfolio=Recording())
    print(json.dumps({"answers": answers, "built": sum(built)}))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--sizes", nargs="+", type=int, default=SIZES)
    parser.add_argument("--repeat", type=int, default=1, help="runs per size (median)")
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child)
        return 0
    compile_bytecode()
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    print("| links | seconds (median) | peak MB | BDD nodes built | answer ok |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            path = Path(tmp) / f"chain_{n}.pl"
            path.write_text(chain_program(n), encoding="utf-8")
            runs = [measure([sys.executable, __file__, "--child", str(path)], env, args.timeout)
                    for _ in range(args.repeat)]
            done = [(run, out) for run, out in runs if run.status == "ok"]
            if not done:
                print(f"| {n} | {runs[0][0].status} {runs[0][0].message} | – | – | – |")
                continue
            result = json.loads(done[0][1])
            expected = 0.3 * 0.9 ** (n - 1)
            ok = math.isclose(result["answers"][f"c({n - 1})"], expected, rel_tol=1e-9)
            seconds = statistics.median(run.seconds for run, _ in done)
            peak = max(run.peak_mb for run, _ in done)
            print(f"| {n} | {seconds:.2f} | {peak:.0f} | {result['built']:,} | "
                  f"{'yes' if ok else 'NO'} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
