#!/usr/bin/env python3
"""Start-up time of ``doorlog query`` (and ``doorlog learn``) on a tiny program.

Why: a plain ``doorlog query`` must not pay for what it does not use -- the
door application, numpy, or ``importlib.metadata``, which the command line
reads applications' entry points with (``doorlog.cli.APPLICATIONS``) for every
other command.  This script runs each command ``--repeat`` times in fresh
processes (median wall time) and lists which of those modules the process
imported (``python -X importtime``).  It first writes the sources' ``.pyc``
files, as ``pip install`` does (see bench_inference.py for why).

    python3 benchmarks/bench_startup.py                       # this checkout
    python3 benchmarks/bench_startup.py --src /path/to/other/checkout/src
"""

from __future__ import annotations

import argparse
import compileall
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WATCHED = ("doorlog.door", "numpy", "importlib.metadata")
PROGRAM = "0.5::a.\nquery(a).\n"
EXAMPLES = "evidence(a, true).\n---\nevidence(a, false).\n"
LEARNABLE = "t(0.3)::a.\n"


def wall_seconds(cmd: list[str], env: dict[str, str], repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def imported(cmd: list[str], env: dict[str, str]) -> list[str]:
    """The WATCHED modules that ``cmd`` (a ``python -m ...`` command) imports."""
    result = subprocess.run([cmd[0], "-X", "importtime", *cmd[1:]], env=env, check=True,
                            capture_output=True, text=True)
    names = {line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines()
             if line.startswith("import time:")}
    return [w for w in WATCHED if any(n == w or n.startswith(w + ".") for n in names)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", type=Path, default=ROOT / "src")
    parser.add_argument("--repeat", type=int, default=21)
    args = parser.parse_args(argv)
    compileall.compile_dir(str(args.src), quiet=1)
    env = {"PYTHONPATH": str(args.src), "PATH": "/usr/bin:/bin"}
    with tempfile.TemporaryDirectory(prefix="doorlog-bench-startup-") as tmp:
        folder = Path(tmp)
        (folder / "tiny.pl").write_text(PROGRAM)
        (folder / "learn.pl").write_text(LEARNABLE)
        (folder / "tiny.ev").write_text(EXAMPLES)
        commands = {
            "doorlog query tiny.pl": ["query", str(folder / "tiny.pl")],
            "doorlog learn learn.pl tiny.ev": ["learn", str(folder / "learn.pl"),
                                               str(folder / "tiny.ev")],
        }
        print(f"| command ({args.src}) | median s of {args.repeat} | min s | imports |")
        print("|---|---|---|---|")
        for name, tail in commands.items():
            cmd = [sys.executable, "-m", "doorlog.cli", *tail]
            times = wall_seconds(cmd, env, args.repeat)
            modules = ", ".join(imported(cmd, env)) or "none of " + ", ".join(WATCHED)
            print(f"| `{name}` | {statistics.median(times):.3f} | {min(times):.3f} | "
                  f"{modules} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
