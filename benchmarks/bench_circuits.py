#!/usr/bin/env python3
"""Circuit sizes, compile times and batched throughput per knowledge compiler.

Why: doorlog has two compilers behind one interface; this shows, per family of
``../shared/bench/gen.py``, what each builds and how long it takes, next to
ProbLog 2 run in the same script with its SDD default and with ``-k ddnnf``
(whole-process wall times).  doorlog's figures come from a child process per
run: end-to-end seconds (grounding, compiling, counting, start-up included),
compile seconds, and nodes and edges of all circuits.  For the largest size
of each family it also times one batched evaluation of the biggest circuit
for 10,000 weight rows (examples per second).

    python3 benchmarks/bench_circuits.py                         # everything
    python3 benchmarks/bench_circuits.py --family grid --sizes 3 4 --knowledge bdd
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_inference import (  # noqa: E402
    DEFAULT_GEN,
    DEFAULT_PROBLOG,
    compare,
    generate,
    measure,
    parse_problog,
    run_tool,
)

ROOT = Path(__file__).resolve().parents[1]
SIZES = {"grid": [3, 4, 5], "ladder": [10, 12, 14, 20], "smokers": [10, 14, 22],
         "nb": [6, 8, 10, 100]}
BATCH = 10_000


def child(path: str, knowledge: str, throughput: bool) -> None:
    """Run in the child process: query, record every compiled circuit, print JSON.

    numpy is imported only for the throughput step, as ``doorlog query`` never
    imports it: otherwise its import would count in every end-to-end time.
    """
    from doorlog import Program
    from doorlog.compilation import Portfolio

    circuits, compile_seconds = [], [0.0]

    class Recording(Portfolio):
        """The default attempts, each compiled circuit and its compile time recorded."""

        def compile(self, *args, **kwargs):
            start = time.perf_counter()
            circuit = super().compile(*args, **kwargs)
            compile_seconds[0] += time.perf_counter() - start
            circuits.append(circuit)
            return circuit

    start = time.perf_counter()
    answers = Program.from_file(path).query(knowledge=knowledge, portfolio=Recording())
    result = {"answers": answers, "seconds": time.perf_counter() - start,
              "compile_seconds": compile_seconds[0],
              "nodes": sum(c.size().nodes for c in circuits),
              "edges": sum(c.size().edges for c in circuits)}
    if throughput and circuits:
        import numpy as np

        biggest = max(circuits, key=lambda c: c.size().edges)
        weights = np.array(biggest.formula.weights, dtype=float).reshape(-1, 2)
        rng = np.random.default_rng(1)
        w1 = np.clip(weights[:, 1] * rng.uniform(0.9, 1.1, (BATCH, len(weights))), 0, 1)
        flat = biggest.flat  # flattening is a one-off cost, not part of the throughput
        start = time.perf_counter()
        biggest.wmc_batch(w1, np.tile(weights[:, 0], (BATCH, 1)), root="evidence", log=True)
        result["examples_per_second"] = BATCH / (time.perf_counter() - start)
        result["batched_circuit_edges"] = flat.edge_count
    print(json.dumps(result))


def run_doorlog(path: Path, knowledge: str, timeout: float, throughput: bool) -> dict:
    cmd = [sys.executable, __file__, "--child", str(path), knowledge]
    if throughput:
        cmd.append("--throughput")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    run, out = measure(cmd, env, timeout)
    if run.status != "ok":
        return {"status": run.status, "message": run.message}
    return {"status": "ok", "wall": run.seconds, "peak_mb": run.peak_mb} | json.loads(out)


def problog_cell(run) -> str:
    return f"{run.seconds:.2f}" if run.status == "ok" else (
        ">timeout" if run.status == "timeout" else "error")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", nargs=2, metavar=("FILE", "KNOWLEDGE"), help=argparse.SUPPRESS)
    parser.add_argument("--throughput", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--family", nargs="+", choices=sorted(SIZES), default=list(SIZES))
    parser.add_argument("--sizes", nargs="+", type=int)
    parser.add_argument("--knowledge", nargs="+", default=["bdd", "ddnnf"])
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--no-problog", action="store_true")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    if args.child:
        child(*args.child, args.throughput)
        return 0
    problog = None if args.no_problog or not DEFAULT_PROBLOG.exists() else [str(DEFAULT_PROBLOG)]
    header = ["family", "size"] + [f"{k} {what}" for k in args.knowledge
                                   for what in ("s", "compile s", "nodes/edges", "ex/s")]
    header += ["ProbLog sdd s", "ProbLog ddnnf s", "answers agree"]
    print("| " + " | ".join(header) + " |\n|" + "---|" * len(header), flush=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="doorlog-circuits-") as tmp:
        for family in args.family:
            sizes = args.sizes or SIZES[family]
            for size in sizes:
                path = generate(DEFAULT_GEN, Path(tmp), family, size)
                ours = {k: run_doorlog(path, k, args.timeout, size == sizes[-1])
                        for k in args.knowledge}
                theirs = {}
                if problog:
                    for option in ("sdd", "ddnnf"):
                        theirs[option] = run_tool([*problog, str(path), "-k", option,
                                                   "--format", "prolog"], dict(os.environ),
                                                  args.timeout, 1, parse_problog)
                rows.append({"family": family, "size": size, "doorlog": ours,
                             "problog": {k: v.__dict__ for k, v in theirs.items()}})
                print(markdown_row(family, size, ours, theirs), flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=str) + "\n")
    return 0


def markdown_row(family: str, size: int, ours: dict, theirs: dict) -> str:
    cells = [family, str(size)]
    for result in ours.values():
        if result["status"] != "ok":
            cells += [">timeout" if result["status"] == "timeout" else "error", "–", "–", "–"]
            continue
        rate = result.get("examples_per_second")
        cells += [f"{result['wall']:.2f}", f"{result['compile_seconds']:.2f}",
                  f"{result['nodes']}/{result['edges']}", f"{rate:,.0f}" if rate else "–"]
    cells += [problog_cell(theirs[k]) if k in theirs else "–" for k in ("sdd", "ddnnf")]
    reference = next((r.answers for r in theirs.values() if r.status == "ok"), None)
    agreements = [compare({_norm(a): p for a, p in r["answers"].items()}, reference)
                  for r in ours.values() if r["status"] == "ok"]
    cells.append(", ".join(agreements) or "–")
    return "| " + " | ".join(cells) + " |"


def _norm(atom: str) -> str:
    return "".join(atom.split())


if __name__ == "__main__":
    sys.exit(main())
