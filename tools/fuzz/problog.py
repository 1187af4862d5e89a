"""ProbLog 2.3 as a second reference (oracle 5), when it is installed beside us.

ProbLog is never a dependency of doorlog or of its tests: the campaign uses
it only when ``--problog PATH`` names its command line (by default
``/tmp/pbvenv/bin/problog`` when that exists), and only on *generated*
programs, whose fragment both engines read the same way (a mutated program
may hit one of the documented differences).  Its answers are compared with
doorlog's as the enumeration's are (an answer one side leaves out must be 0);
a ProbLog error must be matched by a doorlog error, and inconsistent evidence
by ``InconsistentEvidenceError``.  A ProbLog run past its time limit is
counted, never failed: ProbLog is the one under no contract here.

ProbLog also tells a doorlog hang apart from a program no engine can answer
(``between(0, 10^400, X)`` with ``X`` tested later is 10^400 proofs to try):
a program doorlog hangs on and ProbLog does not answer either
(:func:`problog_cannot_answer`: no answer within ``hang_check_timeout``, or
ProbLog's own crash) is counted as such and kept in ``OUT/hard/``, not
failed.  A clean ProbLog error about the program is an answer: doorlog
should have given its own, not hung.
"""

from __future__ import annotations

import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

DEFAULT = Path("/tmp/pbvenv/bin/problog")
CRASH = ("An unexpected error has occurred.", "Traceback (most recent call last)")
"""What ProbLog prints for an exception of its own (a recursion limit, say),
rather than an error about the program."""
RESULT = re.compile(r"^problog_result\((.*), ([^,()]+)\)\.$")


@dataclass
class ProblogRun:
    """ProbLog's answers, or its error line, or ``timeout``."""

    answers: dict[str, float] | None
    error: str = ""
    crashed: bool = False
    """ProbLog failed on an exception of its own (a traceback, a recursion limit),
    not with an error about the program."""

    @property
    def inconsistent(self) -> bool:
        return "InconsistentEvidence" in self.error


def default_command() -> str | None:
    return str(DEFAULT) if DEFAULT.exists() else None


def run_problog(command: str, text: str, timeout: float) -> ProblogRun:
    with tempfile.TemporaryDirectory(prefix="doorlog-fuzz-problog-") as folder:
        path = Path(folder, "program.pl")
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            done = subprocess.run([command, str(path), "--format", "prolog"], cwd=folder,
                                  capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return ProblogRun(None, "timeout")
    output = (done.stdout + done.stderr).strip()
    if done.returncode != 0:
        return ProblogRun(None, output.splitlines()[-1] if output else
                          f"exit {done.returncode}", any(sign in output for sign in CRASH))
    answers = {}
    for line in done.stdout.splitlines():
        found = RESULT.match(line.strip())
        if found:
            answers[found.group(1)] = float(found.group(2))
    return ProblogRun(answers)


def problog_cannot_answer(command: str, text: str, timeout: float) -> bool:
    """Whether ProbLog, too, gives neither answers nor an error about the program
    within ``timeout`` seconds (it times out, or crashes)."""
    run = run_problog(command, text, timeout)
    return run.error == "timeout" or run.crashed
