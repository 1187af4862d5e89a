"""The four oracles, as checks over the worker's replies.

1. *No traceback*: every step ends within its budget (else ``hang``), the
   worker survives (else ``crash``), and any exception that escapes is a
   ``DoorlogError`` (else ``traceback``).  The command line exits 0 or 1 (an
   argparse usage error, exit 2 with ``usage:``, is the one exception: it is
   counted, not failed) and on exit 1 prints one line ``ClassName: message``
   (after any progress lines; a ``ParseError``'s source line and caret may
   follow it).
2. *Compilers agree*: ``bdd`` and ``ddnnf`` give the same answers to 1e-9, or
   the same error class.
3. *Enumeration*: on generated programs, the answers (or the
   ``InconsistentEvidenceError``) equal brute-force world enumeration.
4. *Round trip*: printing the parsed clauses with ``str(term)`` and parsing
   them again gives the same clauses (up to variable names).
5. *ProbLog* (when installed; see ``problog.py``): on generated programs,
   doorlog's answers (or its error) are ProbLog 2.3's, except where ProbLog
   rejects with ``NegativeCycle`` (README, Known differences) or crashes on a
   program the enumeration answers, which is counted instead.

Each check returns ``Failure`` records; ``Failure.signature`` groups them into
candidate bugs (numbers and quoted parts of the message left out).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from tools.fuzz.compare import against_enumeration, against_reference, between_runs
from tools.fuzz.problog import ProblogRun
from tools.fuzz.worlds import Expected

ERROR_LINE = re.compile(r"^[A-Z][A-Za-z0-9_]*: \S")
PROGRESS_LINE = re.compile(r"^iteration \d+: log-likelihood ")
CARET_LINE = re.compile(r"^ *\^$")


@dataclass
class Failure:
    oracle: str      # traceback, hang, crash, cli, compilers, enumeration, roundtrip, problog,
                     # api, accepted
    step: str        # which run: api-bdd, api-ddnnf, cli, cli-process, roundtrip, ...
    kind: str        # exception class, "exit 2", "differ", ...
    message: str

    @property
    def signature(self) -> str:
        text = re.sub(r"'[^']*'|\"[^\"]*\"", "Q", self.message.splitlines()[0]
                      if self.message else "")
        text = re.sub(r"\d+(\.\d+)?(e-?\d+)?", "N", text)
        text = re.sub(r"[a-z]+\d+", "P", text)
        return f"{self.oracle}|{self.step}|{self.kind}|{text[:80]}"

    def to_dict(self) -> dict:
        return {"oracle": self.oracle, "step": self.step, "kind": self.kind,
                "message": self.message}


def no_escape(step: str, reply: dict) -> list[Failure]:
    """Oracle 1 for any step: ended in time, worker alive, only DoorlogErrors escape."""
    if "hang" in reply:
        return [Failure("hang", step, "hang", f"no answer within {reply['hang']} s")]
    if "crash" in reply:
        return [Failure("crash", step, f"exit {reply['crash']}", "the process died")]
    if "error" in reply and not reply["doorlog"]:
        return [Failure("traceback", step, reply["error"],
                        f"{reply['message']}\n{reply['traceback']}")]
    return []


def cli_contract(step: str, reply: dict) -> list[Failure]:
    """Oracle 1 for a command-line run (in-process ``main`` or a real process)."""
    found = no_escape(step, reply)
    if found or "error" in reply:
        return found
    code, stderr = reply["code"], reply.get("stderr", "")
    if "Traceback (most recent call last)" in stderr:
        return [Failure("traceback", step, "stderr", stderr[-1500:])]
    if code == 2 and "usage:" in stderr:
        return []
    if code not in (0, 1):
        return [Failure("cli", step, f"exit {code}", stderr.strip()[:500])]
    if code == 1:
        lines = [ln for ln in stderr.rstrip("\n").split("\n") if not PROGRESS_LINE.match(ln)]
        if not lines or not ERROR_LINE.match(lines[0]):
            return [Failure("cli", step, "stderr", f"not 'Class: message': {stderr[:500]!r}")]
        rest = lines[1:]
        caret = len(rest) == 2 and CARET_LINE.match(rest[1])
        if rest and not caret:
            return [Failure("cli", step, "stderr", f"more than one line: {stderr[:500]!r}")]
    return []


def usage_error(reply: dict) -> bool:
    return reply.get("code") == 2 and "usage:" in reply.get("stderr", "")


def compilers(bdd: dict, ddnnf: dict) -> list[Failure]:
    """Oracle 2 (only when both runs ended: hangs and crashes are oracle 1's)."""
    if any(k in r for r in (bdd, ddnnf) for k in ("hang", "crash")):
        return []
    if "answers" in bdd and "answers" in ddnnf:
        problems = between_runs(bdd["answers"], ddnnf["answers"])
        return [Failure("compilers", "api", "differ", "bdd vs ddnnf: " + "; ".join(
            problems[:5]))] if problems else []
    kinds = [r.get("error", "answers") for r in (bdd, ddnnf)]
    if kinds[0] == kinds[1] or any(k.endswith("LimitError") for k in kinds):
        return []
    return [Failure("compilers", "api", "outcome",
                    f"bdd: {_outcome(bdd)}; ddnnf: {_outcome(ddnnf)}")]


def _outcome(reply: dict) -> str:
    if "answers" in reply:
        return f"answers {dict(list(reply['answers'].items())[:4])}"
    return f"{reply.get('error')}: {reply.get('message', '')[:200]}"


def enumeration(step: str, expected: Expected, reply: dict) -> list[Failure]:
    """Oracle 3 for one compiler's run of a generated program."""
    if any(k in reply for k in ("hang", "crash")) or ("error" in reply and not reply["doorlog"]):
        return []
    if expected.inconsistent:
        if reply.get("error") == "InconsistentEvidenceError":
            return []
        return [Failure("enumeration", step, "consistent",
                        f"evidence has probability 0; doorlog gave {_outcome(reply)}")]
    if "error" in reply:
        return [Failure("enumeration", step, reply["error"],
                        f"error on a valid program: {reply['message']}")]
    problems = against_enumeration(expected, reply["answers"])
    return [Failure("enumeration", step, "differ", "; ".join(problems[:5]))] if problems else []


def roundtrip(reply: dict) -> list[Failure]:
    """Oracle 4 (a hang or a printer that raises is oracle 1's, at step ``roundtrip``)."""
    found = no_escape("roundtrip", reply)
    if found:
        return found
    if "error" in reply:
        return [Failure("roundtrip", "roundtrip", reply["error"], reply["message"])]
    if reply["parsed"] and not reply["same"]:
        return [Failure("roundtrip", "roundtrip", "differ", reply["detail"])]
    return []


def known_problog_failure(run: ProblogRun, expected: Expected | None) -> bool:
    """ProbLog gives no answer to a program the enumeration answers: it rejects
    it with ``NegativeCycle`` (some stratified programs with a negation inside
    an unrelated positive cycle: README, Known differences), or it crashes on an
    exception of its own.  Oracle 3 checks doorlog's answers there."""
    return expected is not None and run.answers is None and (
        run.crashed or run.error.startswith("NegativeCycle"))


def problog(run: ProblogRun, reply: dict) -> list[Failure]:
    """Oracle 5: doorlog's run (``api-bdd``) of a generated program against ProbLog's."""
    if run.error == "timeout" or any(k in reply for k in ("hang", "crash")) or (
            "error" in reply and not reply["doorlog"]):
        return []       # ProbLog is under no time limit of ours; escapes are oracle 1's
    if run.answers is None:
        if "error" not in reply:
            return [Failure("problog", "api-bdd", "outcome", f"ProbLog: {run.error[:200]}; "
                            f"doorlog gave {_outcome(reply)}")]
        if run.inconsistent != (reply["error"] == "InconsistentEvidenceError"):
            return [Failure("problog", "api-bdd", "error", f"ProbLog: {run.error[:200]}; "
                            f"doorlog: {_outcome(reply)}")]
        return []
    if "error" in reply:
        return [Failure("problog", "api-bdd", reply["error"], f"ProbLog answered "
                        f"{dict(list(run.answers.items())[:4])}; doorlog: {reply['message']}")]
    problems = against_reference(run.answers, reply["answers"], "ProbLog")
    return [Failure("problog", "api-bdd", "differ", "; ".join(problems[:5]))] if problems \
        else []
