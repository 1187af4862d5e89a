#!/usr/bin/env python3
"""Time doorlog against ProbLog on the scaling families of ``gen.py``.

Why: doorlog's selling points over ProbLog are speed on programs that split
into independent parts (nb) and sane behaviour on cyclic ones (grid, smokers).
This script keeps those claims honest.  Every run is a fresh subprocess, so the
wall time includes interpreter start-up -- the same thing ProbLog's reference
figures measure -- and the peak resident memory of that one process can be
read.  Answers are compared atom by atom, so a fast wrong answer shows up.

    python3 benchmarks/bench_inference.py                      # all families
    python3 benchmarks/bench_inference.py --family nb --sizes 10 100 --json nb.json
"""

from __future__ import annotations

import argparse
import compileall
import json
import math
import os
import re
import resource
import shlex
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_GEN = ROOT.parent / "shared" / "bench" / "gen.py"
DEFAULT_PROBLOG = Path("/tmp/pbvenv/bin/problog")
GNU_TIME = Path("/usr/bin/time")
DEFAULT_SIZES = {
    "grid": [3, 4, 5, 6],
    "ladder": [5, 10, 12, 14, 20, 40],
    "smokers": [10, 14, 22, 30, 40],
    "nb": [1, 6, 8, 10, 100, 1000],
}
TOLERANCE = 1e-9
PROBLOG_RESULT = re.compile(r"^problog_result\((.*), ([^,]+)\)\.$")


@dataclass
class Run:
    """One process run: wall seconds, peak RSS in MB, and its answers (None if it failed)."""

    status: str  # "ok", "timeout" or "error"
    seconds: float = math.nan
    peak_mb: float = math.nan
    answers: dict[str, float] | None = None
    message: str = ""


@dataclass
class Row:
    """One line of the results table (answers left out: they are compared, not stored)."""

    family: str
    size: int
    doorlog: Run | None
    problog: Run | None
    agree: str

    @property
    def ratio(self) -> float | None:
        """ProbLog's time over doorlog's, when both finished."""
        ours, theirs = self.doorlog, self.problog
        if ours and theirs and ours.status == theirs.status == "ok" and ours.seconds > 0:
            return theirs.seconds / ours.seconds
        return None

    def to_json(self) -> dict:
        """The row as plain JSON data (NaN becomes null)."""
        def run(r: Run | None) -> dict | None:
            if r is None:
                return None
            return {"status": r.status, "message": r.message,
                    "seconds": None if math.isnan(r.seconds) else r.seconds,
                    "peak_mb": None if math.isnan(r.peak_mb) else round(r.peak_mb, 1)}
        return {"family": self.family, "size": self.size, "doorlog": run(self.doorlog),
                "problog": run(self.problog), "ratio": self.ratio, "agree": self.agree}

    def cells(self) -> list[str]:
        """The row's Markdown cells."""
        ratio = "–" if self.ratio is None else f"{self.ratio:.2f}"
        return [self.family, str(self.size), *cell(self.doorlog), *cell(self.problog),
                ratio, self.agree]


def generate(gen: Path, outdir: Path, family: str, size: int) -> Path:
    """Write ``<family>_<size>.pl`` with gen.py and return its path."""
    subprocess.run([sys.executable, str(gen), str(outdir), family, str(size)],
                   check=True, stdout=subprocess.DEVNULL)
    return outdir / f"{family}_{size}.pl"


def _wait(proc: subprocess.Popen, timeout: float) -> tuple[int, resource.struct_rusage] | None:
    """Reap ``proc`` within ``timeout`` s; returns (status, rusage) or None on timeout.

    os.wait4 gives this child's own rusage (ru_maxrss of it and its reaped
    descendants), unlike RUSAGE_CHILDREN, which is the maximum over all
    children so far.
    """
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                return proc.returncode, usage
            time.sleep(0.005)
    finally:
        if proc.returncode is None:  # timed out, or we were interrupted: no orphans
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return None


def measure(cmd: list[str], env: dict[str, str], timeout: float) -> tuple[Run, str]:
    """Run ``cmd`` once in its own process group; returns the Run (no answers) and stdout."""
    with tempfile.TemporaryDirectory() as tmp:
        out, err, tfile = (Path(tmp) / name for name in ("out", "err", "time"))
        wrapped = ([str(GNU_TIME), "-f", "%e %M", "-o", str(tfile), *cmd]
                   if GNU_TIME.exists() else cmd)
        start = time.perf_counter()
        with out.open("w") as fout, err.open("w") as ferr:
            proc = subprocess.Popen(wrapped, stdout=fout, stderr=ferr, env=env,
                                    start_new_session=True)
            reaped = _wait(proc, timeout)
        seconds = time.perf_counter() - start
        if reaped is None:
            return Run("timeout", message=f"over {timeout:g} s"), ""
        code, usage = reaped
        if code != 0:
            last = (err.read_text(errors="replace").strip().splitlines() or [""])[-1]
            return Run("error", message=f"exit {code}: {last}"), ""
        peak_kb = usage.ru_maxrss
        if GNU_TIME.exists():
            seconds_text, kb_text = tfile.read_text().split()[-2:]
            seconds, peak_kb = float(seconds_text), int(kb_text)
        return Run("ok", seconds, peak_kb / 1024), out.read_text()


def parse_json(text: str) -> dict[str, float]:
    """doorlog's ``--format json`` output."""
    return {normalise(atom): float(p) for atom, p in json.loads(text).items()}


def parse_problog(text: str) -> dict[str, float]:
    """ProbLog's ``--format prolog`` output: ``problog_result(Atom, P).`` lines."""
    answers = {}
    for line in text.splitlines():
        match = PROBLOG_RESULT.match(line.strip())
        if match:
            answers[normalise(match[1])] = float(match[2])
    return answers


def normalise(atom: str) -> str:
    """Atom text without blanks, so ``f(a, b)`` and ``f(a,b)`` compare equal."""
    return "".join(atom.split())


def run_tool(cmd: list[str], env: dict[str, str], timeout: float, repeat: int,
             parse: Callable[[str], dict[str, float]]) -> Run:
    """Run ``cmd`` ``repeat`` times; median time, max peak memory, answers of the last run.

    Stops at the first run that does not succeed and returns that one.
    """
    runs = []
    for _ in range(repeat):
        run, stdout = measure(cmd, env, timeout)
        if run.status != "ok":
            return run
        try:
            run.answers = parse(stdout)
        except ValueError as error:
            return Run("error", message=f"unreadable output: {error}")
        runs.append(run)
    return Run("ok", statistics.median(r.seconds for r in runs),
               max(r.peak_mb for r in runs), runs[-1].answers)


def compare(ours: dict[str, float] | None, theirs: dict[str, float] | None) -> str:
    """``yes`` if the same atoms agree within TOLERANCE, ``no: ...`` naming an atom, else ``–``."""
    if ours is None or theirs is None:
        return "–"
    for atom in sorted(ours.keys() | theirs.keys()):
        if atom not in ours or atom not in theirs:
            side = "doorlog" if atom not in ours else "ProbLog"
            return f"no: {atom} missing from {side}"
        if abs(ours[atom] - theirs[atom]) > TOLERANCE:
            return f"no: {atom} {ours[atom]!r} vs {theirs[atom]!r}"
    return "yes"


def cell(run: Run | None) -> tuple[str, str]:
    """Seconds and MB cells of a run; ``>timeout``, ``error`` or ``–`` when there are none."""
    if run is None:
        return "–", "–"
    if run.status == "timeout":
        return ">timeout", "–"
    if run.status == "error":
        return "error", "–"
    return f"{run.seconds:.2f}", f"{run.peak_mb:.0f}"


def make_row(family: str, size: int, ours: Run | None, theirs: Run | None) -> Row:
    """The table row for one family size."""
    return Row(family, size, ours, theirs,
               compare(ours and ours.answers, theirs and theirs.answers))


def markdown(rows: list[Row]) -> str:
    """The rows as a Markdown table."""
    header = ["family", "size", "doorlog s (median)", "doorlog peak MB", "ProbLog s",
              "ProbLog peak MB", "ratio (ProbLog / doorlog)", "answers agree"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row.cells()) + " |" for row in rows]
    return "\n".join(lines)


def bench_family(family: str, sizes: list[int], args: argparse.Namespace,
                 problog: list[str] | None, workdir: Path) -> list[Row]:
    """Benchmark one family at growing sizes, dropping a tool after its first timeout."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT / "src"), env.get("PYTHONPATH")) if p)
    timed_out = {"doorlog": False, "problog": False}
    skipped = Run("timeout", message="skipped after a smaller size timed out")
    rows = []
    for size in sizes:
        path = generate(args.gen, workdir, family, size)
        ours = skipped if timed_out["doorlog"] else run_tool(
            [*DOORLOG, "query", str(path), "--format", "json"],
            env, args.timeout, args.repeat, parse_json)
        theirs = None
        if problog:
            theirs = skipped if timed_out["problog"] else run_tool(
                [*problog, str(path), "--format", "prolog"],
                dict(os.environ), args.timeout, args.problog_repeat, parse_problog)
        for tool, run in (("doorlog", ours), ("problog", theirs)):
            if run and run.status == "timeout":
                timed_out[tool] = True
            if run and run.status == "error":
                print(f"note: {tool} failed on {family} {size}: {run.message}",
                      file=sys.stderr)
        rows.append(make_row(family, size, ours, theirs))
        print("  " + markdown(rows[-1:]).splitlines()[-1], file=sys.stderr, flush=True)
    return rows


DOORLOG = [sys.executable, "-c", "import sys; from doorlog.cli import main; sys.exit(main())"]
"""What the ``doorlog`` console script runs (``-m doorlog.cli`` would add runpy's start-up)."""


def compile_bytecode() -> None:
    """Write doorlog's ``.pyc`` files, as ``pip install`` does for ProbLog.

    An editable install has none, and with PYTHONDONTWRITEBYTECODE set every run
    would compile the sources again: tens of milliseconds that no installed copy pays.
    """
    compileall.compile_dir(ROOT / "src" / "doorlog", quiet=1)


def problog_command(option: str | None) -> list[str] | None:
    """ProbLog's command line, or None (with a note) when it is not available."""
    if option:
        return shlex.split(option)
    if DEFAULT_PROBLOG.exists():
        return [str(DEFAULT_PROBLOG)]
    print(f"note: {DEFAULT_PROBLOG} not found; ProbLog columns skipped (use --problog CMD)",
          file=sys.stderr)
    return None


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", nargs="+", choices=sorted(DEFAULT_SIZES),
                        default=list(DEFAULT_SIZES), help="families to run (default: all)")
    parser.add_argument("--sizes", nargs="+", type=int,
                        help="sizes for every chosen family (default: per-family list)")
    parser.add_argument("--gen", type=Path, default=DEFAULT_GEN,
                        help="path of gen.py (default: ../shared/bench/gen.py from the repo)")
    parser.add_argument("--problog", help=f"ProbLog command (default: {DEFAULT_PROBLOG})")
    parser.add_argument("--no-problog", action="store_true", help="time doorlog only")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="doorlog runs per size")
    parser.add_argument("--problog-repeat", type=int, default=3, help="ProbLog runs per size")
    parser.add_argument("--json", type=Path, help="also write the rows to this JSON file")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so _wait kills the child
    if not args.gen.is_file():
        sys.exit(f"error: benchmark generator {args.gen} not found; pass --gen PATH/gen.py")
    problog = None if args.no_problog else problog_command(args.problog)
    compile_bytecode()
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="doorlog-bench-") as tmp:
        for family in args.family:
            sizes = args.sizes or DEFAULT_SIZES[family]
            rows += bench_family(family, sizes, args, problog, Path(tmp))
    print(markdown(rows))
    if args.json:
        args.json.write_text(json.dumps([row.to_json() for row in rows], indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
