"""``python -m tools.fuzz``: a fuzzing and differential-testing run (see README.md here).

    python -m tools.fuzz --n 100000 --seed S --out FOLDER [--inputs programs,door,lfi,api]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from tools.fuzz.campaign import Settings, run_programs
from tools.fuzz.problog import DEFAULT, default_command
from tools.fuzz.record import Recorder

INPUTS = ("programs", "door", "lfi", "api")


def shard(text: str) -> tuple[int, int]:
    k, _, m = text.partition("/")
    if not (k.isdigit() and m.isdigit() and int(k) < int(m)):
        raise argparse.ArgumentTypeError(f"{text!r} is not K/M with 0 <= K < M")
    return int(k), int(m)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m tools.fuzz",
                                     description="Fuzz doorlog: generated, mutated and "
                                     "pathological programs, door, LFI and API inputs.")
    parser.add_argument("--n", type=int, default=1000, help="programs (default 1000)")
    parser.add_argument("--seed", default="0")
    parser.add_argument("--out", type=Path, help="folder for failures and summary.json")
    parser.add_argument("--inputs", default="programs,door,lfi,api",
                        help=f"comma-separated, of {','.join(INPUTS)}")
    parser.add_argument("--cases", type=int, default=300,
                        help="door, LFI and API cases each (default 300)")
    parser.add_argument("--budget", type=float, default=10.0,
                        help="seconds per run before it is a hang (default 10)")
    parser.add_argument("--memory-mb", type=int, default=3000)
    parser.add_argument("--max-minutes", type=float, default=0,
                        help="stop the programs after this long, whatever --n (0: never)")
    parser.add_argument("--cli-every", type=int, default=2,
                        help="doorlog.cli.main on every k-th program (0: never)")
    parser.add_argument("--process-every", type=int, default=50,
                        help="a real doorlog process on every k-th program (0: never)")
    parser.add_argument("--mix", default="0.55,0.43",
                        help="shares of generated and mutated programs; the rest are "
                        "pathological (default 0.55,0.43)")
    parser.add_argument("--max-worlds", type=int, default=1 << 16)
    parser.add_argument("--problog", default=default_command(),
                        help="ProbLog 2.3's command line, for oracle 5 on generated programs "
                        f"(default {DEFAULT} when it exists; 'none': off)")
    parser.add_argument("--problog-every", type=int, default=10,
                        help="ProbLog on every k-th program when it is generated (default 10)")
    parser.add_argument("--shard", type=shard, default=(0, 1), metavar="K/M",
                        help="only programs whose index is K modulo M, for M parallel runs "
                        "of one seed, each with its own --out (default 0/1)")
    parser.add_argument("--no-shrink", action="store_true")
    parser.add_argument("--shrink-per-signature", type=int, default=5,
                        help="shrink the first k failures of each signature (0: all)")
    args = parser.parse_args(argv)
    unknown = set(args.inputs.split(",")) - set(INPUTS)
    if unknown:
        parser.error(f"unknown inputs {', '.join(sorted(unknown))}")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    settings = Settings(n=args.n, seed=args.seed, budget=args.budget, memory_mb=args.memory_mb,
                        cli_every=args.cli_every, process_every=args.process_every,
                        max_worlds=args.max_worlds, shrink=not args.no_shrink,
                        problog=None if args.problog in (None, "none") else args.problog,
                        problog_every=args.problog_every, max_seconds=args.max_minutes * 60,
                        shard=args.shard,
                        mix=tuple(float(x) for x in args.mix.split(",")))
    recorder = Recorder(args.out, args.shrink_per_signature)
    counts: Counter = Counter()
    inputs = args.inputs.split(",")
    started = time.monotonic()

    def progress(done: int, now: Counter) -> None:
        if done % 500 == 0:
            rate = done / max(now["seconds"], 1e-9)
            print(f"{done} programs, {now['seconds']} s ({rate:.1f}/s), "
                  f"{recorder.count} failures", file=sys.stderr, flush=True)
            recorder.write_summary(counts | now)

    if "programs" in inputs:
        counts.update(run_programs(settings, recorder, progress))
    if any(kind in inputs for kind in ("door", "lfi", "api")):
        from tools.fuzz.cases import run_cases

        for kind in ("door", "lfi", "api"):
            if kind in inputs:
                found = run_cases(kind, args.cases, settings, recorder)
                counts.update({f"{kind}: {k}": v for k, v in found.items()})
    counts["seconds"] = round(time.monotonic() - started, 1)
    recorder.write_summary(counts)
    summary = recorder.summary(counts)
    print(json.dumps({"counts": summary["counts"], "failures": summary["failures"],
                      "failures by oracle": summary["failures by oracle"],
                      "signatures": [(s["signature"], s["count"])
                                     for s in summary["signatures"]]}, indent=1))
    return 1 if recorder.count else 0


if __name__ == "__main__":
    sys.exit(main())
