"""Learning from 10^5 and 10^6 examples: in memory, streamed from disk, on a Dask cluster.

Why: issue 18 (examples streamed in chunks, the E-step on Dask workers).
The noisy-or topic model of ``../shared/bench/lfi_bench.py`` (issue114
encoding, 4 topics x 15 words, fully observed) is learnt for a fixed number
of EM iterations (``min_improvement=0``) in three modes, each in a
fresh process so its peak memory is its own:

- ``memory``: the evidence file read whole (``read_examples``), as before;
- ``stream``: the same examples from a Parquet copy (``ColumnSource``, in
  chunks of 50,000 rows) -- also timed from the evidence file
  (``EvidenceSource``) for the read alone;
- ``cluster``: as ``stream``, the E-step on a ``LocalCluster`` of
  ``--workers`` single-threaded worker processes;
- ``read`` / ``distinct``: reading alone, the evidence file in chunks (the
  sum of the chunks' distinct examples) / the Parquet copy (the distinct
  examples of the whole file, the rows the E-step evaluates).

Reported per run: read + compile seconds, median seconds per iteration
(wall, and CPU of the client and of all workers together), CPU seconds of
the client and of each worker (the machine is shared: wall
time there is a share of two cores), peak RSS of the client and of each
worker, bytes shipped to the workers once (the parts, pickled) and bytes
moved per iteration (parameter values out, expected counts back, pickled).

    python3 benchmarks/bench_distributed.py --sizes 100000 --json dist.json
    nice -n 10 python3 benchmarks/bench_distributed.py --sizes 1000000 --modes stream cluster
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LFI_BENCH = ROOT.parent / "shared" / "bench" / "lfi_bench.py"
LINE = re.compile(r"evidence\((.+),\s*(true|false)\)\.")


def generate(folder: Path, size: int) -> tuple[Path, Path, Path]:
    """The model, the evidence file and a Parquet copy (one boolean column per atom)."""
    folder.mkdir(parents=True, exist_ok=True)
    model, evidence = folder / "noisyor.pl", folder / "noisyor.ev"
    table = folder / "noisyor.parquet"
    if not evidence.exists():
        subprocess.run([sys.executable, str(LFI_BENCH), "gen", str(folder), "--topics", "4",
                        "--words", "15", "--examples", str(size), "--seed", "1"], check=True,
                       stdout=subprocess.DEVNULL)
    if not table.exists():
        to_parquet(evidence, table)
    return model, evidence, table


def to_parquet(evidence: Path, table: Path, batch: int = 100_000) -> None:
    """Blocks of plain ``evidence(atom, true|false).`` lines as rows of a Parquet file."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, list] = {}
    writer, rows = None, 0

    def flush():
        nonlocal writer, columns, rows
        data = pa.table({a: pa.array(v, type=pa.bool_()) for a, v in columns.items()})
        writer = writer or pq.ParquetWriter(table, data.schema)
        writer.write_table(data)
        columns, rows = {a: [] for a in columns}, 0

    row: dict[str, bool] = {}
    with evidence.open() as handle:
        for line in handle:
            if line.startswith("---"):
                add(columns, row, rows)
                row, rows = {}, rows + 1
                if rows == batch:
                    flush()
            elif match := LINE.match(line.strip()):
                row[match[1]] = match[2] == "true"
    add(columns, row, rows)
    flush()
    writer.close()


def add(columns: dict[str, list], row: dict[str, bool], before: int) -> None:
    for atom in row:
        if atom not in columns:
            columns[atom] = [None] * before
    for atom, values in columns.items():
        values.append(row.get(atom))


def run_one(mode: str, model: str, examples: str, iterations: int, workers: int) -> dict:
    """One learning run in this process (called by ``main`` in a fresh process)."""
    import doorlog.lfi.learner as learner
    from doorlog.lfi import learn, read_examples
    from doorlog.lfi.distributed import cluster_client
    from doorlog.lfi.sources import ColumnSource, EvidenceSource, distinct_examples

    started = time.perf_counter()
    if mode == "read":
        count = sum(len(chunk) for chunk in EvidenceSource(examples).chunks())
        return {"read_s": time.perf_counter() - started, "distinct_per_chunk_total": count,
                "client_peak_mb": _peak_mb()}
    if mode == "distinct":
        count = len(distinct_examples(ColumnSource(examples)))
        return {"read_s": time.perf_counter() - started, "distinct": count,
                "client_peak_mb": _peak_mb()}
    source = read_examples(examples) if mode == "memory" else ColumnSource(examples)
    steps = []
    wrapped = learner._dask_estep

    def capture(*args):
        steps.append(wrapped(*args))
        return steps[-1]

    learner._dask_estep = capture  # to read the bytes the E-step moved
    with cluster_client(workers=workers if mode == "cluster" else None) as client:
        cpu: list[tuple[float, float]] = []  # (client, workers) CPU s after each E-step
        ends: list[float] = []  # wall time after each E-step

        def clock(iteration, _):
            ends.append(time.perf_counter())
            cpu.append((_cpu_s(), 0.0 if client is None else sum(client.run(_cpu_s).values())))

        result = learn(model, source, max_iter=iterations, min_improvement=0.0,
                       client=client, progress=clock)
        workers_mb = [] if client is None else sorted(client.run(_peak_mb).values())
        workers_cpu = [] if client is None else sorted(client.run(_cpu_s).values())
        # the last E-step (no M-step follows) is in no iteration's seconds
        last = ends[-1] - ends[-2] if len(ends) > 1 else 0.0
        row = {"read_and_compile_s": ends[-1] - started - sum(result.iteration_seconds) - last,
               "compile_s": result.compile_seconds,
               "iterations": result.iterations,
               "per_iteration_s": statistics.median(result.iteration_seconds),
               "per_iteration_client_cpu_s": statistics.median(
                   b[0] - a[0] for a, b in zip(cpu, cpu[1:], strict=False)),
               "per_iteration_worker_cpu_s": statistics.median(
                   b[1] - a[1] for a, b in zip(cpu, cpu[1:], strict=False)),
               "log_likelihood": result.log_likelihood, "client_peak_mb": _peak_mb(),
               "worker_peak_mb": workers_mb, "client_cpu_s": _cpu_s(),
               "worker_cpu_s": workers_cpu,
               "weights": result.weights}
        if steps:
            step = steps[0]
            row["shipped_once_bytes"] = step.bytes_shipped
            row["bytes_per_iteration"] = (step.bytes_sent + step.bytes_received) / (
                result.iterations + 1)
    return row


def _cpu_s() -> float:
    """CPU seconds of this process so far: on a loaded machine, what wall time is not."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=int, default=[100_000])
    parser.add_argument("--modes", nargs="+",
                        default=["read", "distinct", "memory", "stream", "cluster"])
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--workdir", type=Path, default=Path("/tmp/doorlog-bench-distributed"))
    parser.add_argument("--json", type=Path)
    parser.add_argument("--one", nargs=5, metavar=("MODE", "MODEL", "EXAMPLES", "IT", "W"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        mode, model, examples, iterations, workers = args.one
        print(json.dumps(run_one(mode, model, examples, int(iterations), int(workers))))
        return 0
    if not LFI_BENCH.exists():
        print(f"{LFI_BENCH} not found", file=sys.stderr)
        return 1
    rows = []
    for size in args.sizes:
        model, evidence, table = generate(args.workdir / str(size), size)
        for mode in args.modes:
            examples = evidence if mode in ("read", "memory") else table
            started = time.perf_counter()
            out = subprocess.run([sys.executable, __file__, "--one", mode, str(model),
                                  str(examples), str(args.iterations), str(args.workers)],
                                 check=True, capture_output=True, text=True).stdout
            row = {"examples": size, "mode": mode, "wall_s": time.perf_counter() - started}
            row |= json.loads(out.strip().splitlines()[-1])
            rows.append(row)
            print(json.dumps({k: v for k, v in row.items() if k != "weights"}), flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
