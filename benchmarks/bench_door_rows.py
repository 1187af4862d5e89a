#!/usr/bin/env python3
"""Time ``doorlog learn`` and ``doorlog predict --csv`` on a large doors CSV.

Why: the door model sees a door only through its five discretised features
and two labels, so a large file has a few hundred distinct combinations; the
model counts them once (``doorlog.door.model``), and the cost left is reading
and checking the rows (``doorlog.door.data``, column by column).  This script
keeps that claim honest: it writes an N-row CSV by resampling the 60 shipped
doors with a seeded jitter of the handle box (up to 5 % of its size, kept
only where the handle stays 81 % inside the door), then runs, each in fresh
processes,

    doorlog learn door ROWS.csv -o model.pl
    doorlog predict model.pl --csv ROWS.csv          (the CSV of predictions to a file)

and reports the median wall time and the peak resident memory (GNU
``/usr/bin/time``, through ``bench_door.repeated``).

    python3 benchmarks/bench_door_rows.py                       # 100,000 rows, 3 runs
    python3 benchmarks/bench_door_rows.py --rows 10000 --src /path/to/other/checkout/src
"""

from __future__ import annotations

import argparse
import csv
import random
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "benchmarks")]
from bench_door import repeated  # noqa: E402

DATA = ROOT / "data" / "doors.csv"
BOX = ("door_xmin", "door_ymin", "door_xmax", "door_ymax",
       "handle_xmin", "handle_ymin", "handle_xmax", "handle_ymax")
JITTER = 0.05
"""Largest shift of the handle box, as a share of its width / height."""


def inside(row: dict[str, str]) -> float:
    """Share of the handle's area inside the door box."""
    dx0, dy0, dx1, dy1, hx0, hy0, hx1, hy1 = (float(row[c]) for c in BOX)
    width = max(0.0, min(dx1, hx1) - max(dx0, hx0))
    height = max(0.0, min(dy1, hy1) - max(dy0, hy0))
    return width * height / ((hx1 - hx0) * (hy1 - hy0))


def write_rows(path: Path, rows: int, seed: int) -> None:
    doors = list(csv.DictReader(DATA.open(newline="", encoding="utf-8")))
    rng = random.Random(seed)
    with path.open("w", newline="", encoding="utf-8") as handle:
        out = csv.DictWriter(handle, fieldnames=list(doors[0]))
        out.writeheader()
        for number in range(rows):
            base = rng.choice(doors)
            row = dict(base, id=f"r{number}")
            width = float(row["handle_xmax"]) - float(row["handle_xmin"])
            height = float(row["handle_ymax"]) - float(row["handle_ymin"])
            dx, dy = (rng.uniform(-JITTER, JITTER) * s for s in (width, height))
            for name, shift in (("handle_xmin", dx), ("handle_xmax", dx),
                                ("handle_ymin", dy), ("handle_ymax", dy)):
                row[name] = f"{float(row[name]) + shift:.1f}"
            out.writerow(row if inside(row) >= 0.81 else dict(base, id=f"r{number}"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--src", type=Path, default=ROOT / "src",
                        help="the doorlog sources to run (default: this checkout's)")
    args = parser.parse_args(argv)
    env = {"PYTHONPATH": str(args.src), "PATH": "/usr/bin:/bin"}
    python = sys.executable
    with tempfile.TemporaryDirectory(prefix="doorlog-bench-rows-") as tmp:
        rows, model = Path(tmp) / "rows.csv", Path(tmp) / "model.pl"
        write_rows(rows, args.rows, args.seed)
        learn = repeated([python, "-m", "doorlog.cli", "learn", "door", str(rows), "-o",
                          str(model)], args, env)
        predict = (repeated([python, "-m", "doorlog.cli", "predict", str(model), "--csv",
                             str(rows)], args, env) if learn.status == "ok" else learn)
    print(f"| {args.rows:,} rows | median s of {args.repeat} | range s | peak MB |")
    print("|---|---|---|---|")
    for name, run in (("doorlog learn door ROWS.csv", learn),
                      ("doorlog predict MODEL --csv ROWS.csv", predict)):
        cells = (f"{run.seconds:.2f} | {run.message} | {run.peak_mb:.0f}" if run.status == "ok"
                 else f"{run.status}: {run.message} | – | –")
        print(f"| `{name}` | {cells} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
