"""Sort a finished run's hangs: doorlog's defects, or programs ProbLog cannot answer either.

    python -m tools.fuzz.triage OUT [OUT ...] [--timeout 60] [--problog /tmp/pbvenv/bin/problog]

The campaign does this as it goes when ProbLog is installed (see
:mod:`tools.fuzz.problog`); this re-checks the hang failures already written
to ``OUT/failures/`` (a run made before the check existed, or without
ProbLog).  Prints one line per hang and exits 1 if ProbLog answered any of
them in time (answers, or a clean error about the program): those are
doorlog's to fix.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from tools.fuzz.problog import DEFAULT, run_problog


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="+", type=Path)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--problog", default=str(DEFAULT))
    args = parser.parse_args(argv)
    answered = 0
    checked: set[str] = set()
    for out in args.out:
        for found in sorted(out.glob("failures/*/failure.json")):
            failure = json.loads(found.read_text())
            program = found.parent / "program.pl"
            key = f"{failure['seed']}:{failure['index']}"
            if failure["oracle"] != "hang" or key in checked:
                continue
            checked.add(key)  # a program's hangs in several steps are one program
            start = time.monotonic()
            run = run_problog(args.problog, program.read_text(encoding="utf-8",
                                                              errors="surrogatepass"),
                              args.timeout)
            if run.error == "timeout":
                verdict = f"ProbLog gives no answer in {args.timeout:g} s either"
            elif run.crashed:
                verdict = f"ProbLog crashes ({run.error[:80]})"
            else:
                answered += 1
                verdict = (f"ProbLog answers in {time.monotonic() - start:.1f} s"
                           f"{': ' + run.error if run.error else ''}")
            print(f"{found.parent}: {verdict}")
    print(f"{len(checked)} programs hung; ProbLog answered {answered} of them")
    return 1 if answered else 0


if __name__ == "__main__":
    sys.exit(main())
