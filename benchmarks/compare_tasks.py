#!/usr/bin/env python3
"""doorlog's tasks against ProbLog 2.3's on small random programs (issue 14).

    python3 benchmarks/compare_tasks.py --n 200 --out /tmp/compare [--tasks mpe dt]
        [--seed tasks] [--samples 1000] [--max-minutes 40]

Programs come from the fuzzer's generator (``tools/fuzz/generate.py``, program
``i`` from ``Random(f"{seed}:{i}")``), kept when both engines answer their
marginal queries alike (``problog FILE`` and ``Program.query``).  Each task
runs doorlog in-process (the ``Program`` method) and ProbLog as its command
line (``problog TASK FILE``: ProbLog is a reference here, never imported).
Per task, a program counts as agree, differ, doorlog error, problog error or
both error; skip when the program gives the task nothing to do.  Every case
that is not a plain agreement is written to ``OUT/TASK/INDEX/`` (the program
and both outputs), and the counts to ``OUT/counts.json``.

What "agree" means, per task:

- mpe: the same probability (relative 1e-6); the same query values, or
  ProbLog's values are a tie: doorlog's MPE with ProbLog's values added as
  evidence has the same probability.
- map: ProbLog 2.3's ``map`` needs probabilistic facts as queries, so the
  queries are replaced by up to 3 ground probabilistic facts of the program.
  It is not a joint MAP: it turns each query into a decision worth its
  marginal and runs the decision search, so it can return an assignment
  less probable than the MAP.  Both assignments are therefore scored by
  ProbLog itself (``P(assignment | evidence)``, a rule over the query
  literals as the query): agree when they are equal; doorlog's printed
  probability must be that score; "problog not MAP" when doorlog's
  assignment is strictly more probable (documented, not a bug).
- explain: ProbLog's ``explain`` ignores evidence, so the evidence is
  dropped from the program first.  Agree: each query's probability is the
  same, and doorlog's proofs are a disjoint cover (they add up to it).
  The proofs themselves are terms of a BDD, which depend on its variable
  order; "same proofs" counts where the multisets of proof probabilities
  are also equal.
- ground: doorlog's ground program (``to_pl``) read back by ProbLog and by
  doorlog gives the original program's marginals (ProbLog's ground
  programs name an atom's choices alike, and so do doorlog's, so the text
  is compared by what it answers, not line by line).
- dt: up to 3 ground probabilistic facts become ``?::`` decisions, each
  with a cost (``utility(d, -c)``), and the ground queries get utilities;
  agree: the same expected utility (relative 1e-6), decisions equal or
  tied.
- sample: ``--samples`` samples from each engine; each query's frequency
  must lie within 4.5 binomial standard deviations of its exact marginal
  (ProbLog's), an answer of probability 0 or 1 exactly.

Known differences (not doorlog bugs; "known difference" in the counts when
checked as said):

- mpe: ProbLog's MaxSAT answer depends on its grounding, not only on the
  distribution: where doorlog's grounder drops a choice under a body that
  never holds (``b(X), \\+ b(X)``, a findall branch of probability 0) ProbLog
  still multiplies in its likelier value, and some programs give it a
  higher number than any world's probability (``problog mpe`` on doorlog's
  equivalent ground program then answers doorlog's probability; that is
  the check).  ProbLog crashes (``TypeError: bad operand type for unary -``)
  on a query without proof (``0.3::b. c :- fail. query(c).``) and leaves a
  query true in every world out of its output.
- map: ``problog map`` needs probabilistic facts as queries and is not a
  joint MAP (above).
- explain: ProbLog ignores evidence; for a query true in every world it
  prints ``q :- true.`` under other queries' names.
- dt: with several ``utility/2`` facts for one atom ProbLog keeps the last
  one, doorlog adds them up (``doorlog.tasks.dt``); the generated programs
  have one per atom.
- sample: ProbLog's sampler times out on some programs doorlog samples
  exactly, and is wrong on some with ``findall/3`` over probabilistic atoms
  (evidence ``b2(1)`` of probability 0.25, ``findall(T, b2(T), L)`` sampled
  as ``[]`` three times in four); both are counted as ProbLog errors.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from random import Random

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from doorlog import Program  # noqa: E402
from doorlog.cli import _time_limit  # noqa: E402
from doorlog.errors import DoorlogError  # noqa: E402
from tools.fuzz.generate import GenConfig, generate  # noqa: E402
from tools.fuzz.render import render  # noqa: E402

TASKS = ("mpe", "map", "explain", "ground", "dt", "sample")
STATUSES = ("agree", "known difference", "differ", "doorlog error", "problog error",
            "both error", "skip")
RELATIVE = 1e-6
SIGMAS = 4.5
RESULT = re.compile(r"^problog_result\((.*), ([^,()]+)\)\.$")
PROBABILITY = re.compile(r"^% Probability: (\S+)$", re.MULTILINE)
VALUE_LINE = re.compile(r"^\s*(\S.*?):\t([01])\s*$", re.MULTILINE)
SCORE = re.compile(r"^SCORE: (\S+)$", re.MULTILINE)
PROOF = re.compile(r"^(.*?) :- (.*?)\.(?:  % P=(\S+))?$")
FACT = re.compile(r"^([^:;\s]+)::([a-z]\w*(?:\([^A-Z;:\s]*\))?)\.$")
QUERY = re.compile(r"^query\((.*)\)\.$")
EVIDENCE = re.compile(r"^evidence\(")


@dataclass
class Outcome:
    status: str
    note: str = ""
    doorlog: str = ""
    problog: str = ""
    program: str = ""


@dataclass
class Case:
    index: int
    text: str
    marginals: dict[str, float]


class Failed(Exception):
    """An engine could not do the task: its error line."""


def close(a: float, b: float, absolute: float = 1e-9) -> bool:
    return abs(a - b) <= max(absolute, RELATIVE * max(abs(a), abs(b)))


def key(name: str) -> str:
    """An atom as both engines print it, spaces dropped."""
    return name.replace(" ", "")


# --- running the engines -------------------------------------------------------------

class Engines:
    def __init__(self, problog: str, timeout: float):
        self.problog, self.timeout = problog, timeout

    def pb(self, args: list[str], text: str) -> str:
        """ProbLog's standard output for ``problog ARGS FILE``; Failed on an error."""
        with tempfile.TemporaryDirectory(prefix="compare-tasks-") as folder:
            path = Path(folder, "program.pl")
            path.write_text(text, encoding="utf-8")
            command = [self.problog, *args, str(path)]
            try:
                done = subprocess.run(command, cwd=folder, capture_output=True, text=True,
                                      timeout=self.timeout)
            except subprocess.TimeoutExpired:
                raise Failed("timeout") from None
        output = (done.stdout + done.stderr).strip()
        if done.returncode != 0:
            lines = [ln for ln in output.splitlines() if ln.strip()]
            raise Failed(lines[-1] if lines else f"exit {done.returncode}")
        return done.stdout

    def pb_marginals(self, text: str) -> dict[str, float]:
        out = self.pb(["--format", "prolog"], text)  # options before the file: no task
        return {key(m.group(1)): float(m.group(2)) for line in out.splitlines()
                if (m := RESULT.match(line.strip()))}

    def dl(self, run: Callable[[Program], object], text: str) -> object:
        """doorlog's answer; Failed on a DoorlogError, CRASH in the note otherwise."""
        try:
            with _time_limit(self.timeout):  # TimeLimitError, a DoorlogError
                return run(Program.from_string(text))
        except DoorlogError as error:
            raise Failed(f"{type(error).__name__}: {error}") from None
        except Exception:  # a crash is a doorlog bug: keep the traceback
            raise Failed("CRASH " + traceback.format_exc()) from None


def both(engines: Engines, doorlog: Callable[[], object], problog: Callable[[], object]
         ) -> tuple[object, object, Outcome | None]:
    """Run both sides; an Outcome when either failed."""
    got: list[object] = []
    errors: list[str] = []
    for side in (doorlog, problog):
        try:
            got.append(side())
            errors.append("")
        except Failed as error:
            got.append(None)
            errors.append(str(error))
    if errors[0] and errors[1]:
        return None, None, Outcome("both error", "", errors[0], errors[1])
    if errors[0] or errors[1]:
        status = "doorlog error" if errors[0] else "problog error"
        return None, None, Outcome(status, "", errors[0] or repr(got[0]),
                                   errors[1] or str(got[1]))
    return got[0], got[1], None


# --- program variants ----------------------------------------------------------------

def lines_of(text: str) -> list[str]:
    return text.splitlines()


def ground_facts(text: str) -> list[str]:
    """Ground probabilistic facts (``p::atom.``) no evidence names, each once, in order."""
    observed = "\n".join(ln for ln in lines_of(text) if EVIDENCE.match(ln))
    return list(dict.fromkeys(m.group(2) for ln in lines_of(text) if (m := FACT.match(ln))
                              and m.group(2) not in observed))


def without(text: str, pattern: re.Pattern[str]) -> list[str]:
    return [ln for ln in lines_of(text) if not pattern.match(ln)]


def map_program(text: str, rng: Random) -> tuple[str, list[str]] | None:
    facts = ground_facts(text)
    if not facts:
        return None
    chosen = rng.sample(facts, min(3, len(facts)))
    return "\n".join(without(text, QUERY) + [f"query({f})." for f in chosen]) + "\n", chosen


def dt_program(text: str, rng: Random) -> str | None:
    facts = ground_facts(text)
    queries = list(dict.fromkeys(m.group(1) for ln in lines_of(text) if (
        m := QUERY.match(ln)) and not re.search(r"\b[A-Z_]", m.group(1))))
    if not facts or not queries:
        return None
    chosen = set(rng.sample(facts, min(3, len(facts))))
    lines = []
    for ln in without(text, QUERY):
        m = FACT.match(ln)
        lines.append(f"?::{m.group(2)}." if m and m.group(2) in chosen else ln)
    lines += [f"utility({d}, {-rng.randint(1, 5)})." for d in sorted(chosen)]
    lines += [f"utility({q}, {rng.choice([-10, -5, -3, 2, 4, 8, 12])})." for q in queries]
    return "\n".join(lines) + "\n"


# --- the tasks -----------------------------------------------------------------------

def parse_values(text: str) -> dict[str, bool]:
    """``atom`` / ``\\+atom`` lines (mpe) as values."""
    values = {}
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("%"):
            negative = line.startswith("\\+")
            values[key(line[2:] if negative else line)] = not negative
    return values


def task_mpe(engines: Engines, case: Case, rng: Random) -> Outcome:
    explanation, out, failed = both(engines, lambda: engines.dl(lambda p: p.mpe(), case.text),
                                    lambda: engines.pb(["mpe"], case.text))
    if failed:
        return failed
    found = PROBABILITY.findall(out)  # type: ignore[arg-type]
    if not found:
        return Outcome("problog error", "no probability line", problog=str(out))
    pb_p, dl_p = float(found[-1]), explanation.probability  # type: ignore[union-attr]
    shown = explanation.to_text()  # type: ignore[union-attr]
    pb_values = parse_values(str(out))
    dl_values = {key(k): v for k, v in explanation.queries.items()}  # type: ignore[union-attr]
    if not close(pb_p, dl_p):
        return mpe_difference(engines, case, dl_p, pb_p, shown, str(out))
    if all(dl_values.get(k, v) == v for k, v in pb_values.items()):
        return Outcome("agree", "same values", shown, str(out))
    tied = engines.dl(lambda p: p.mpe(evidence=list(pb_values.items())), case.text)
    if close(tied.probability, pb_p):  # type: ignore[attr-defined]
        return Outcome("agree", "tie", shown, str(out))
    return Outcome("differ", "values differ, not a tie", shown, str(out))


def mpe_difference(engines: Engines, case: Case, dl_p: float, pb_p: float, shown: str,
                   out: str) -> Outcome:
    """A known difference when ProbLog's MPE of doorlog's ground program (which has
    the original's marginals: the ground task) is doorlog's: ProbLog's answer then
    depends on how it grounds, not on the distribution."""
    note = f"P {dl_p!r} vs {pb_p!r}"
    try:
        ground = str(engines.dl(lambda p: p.ground().to_pl(), case.text))
        proofless = {f"query({ln[:-len(' :- fail.')]})." for ln in lines_of(ground)
                     if ln.endswith(" :- fail.")}  # ProbLog's mpe crashes on them
        ground = "\n".join(ln for ln in lines_of(ground) if ln not in proofless) + "\n"
        again = float(PROBABILITY.findall(engines.pb(["mpe"], ground))[-1])
    except (Failed, IndexError):
        return Outcome("differ", note, shown, out)
    if close(again, dl_p):
        return Outcome("known difference", f"ProbLog agrees on doorlog's ground program: "
                       f"{note}", shown, out)
    return Outcome("differ", f"{note}; ProbLog on doorlog's ground program {again!r}",
                   shown, out)


def assignment_probability(engines: Engines, text: str, values: dict[str, bool]) -> float:
    """P(values | evidence) as ProbLog computes it."""
    body = ", ".join(q if v else f"\\+{q}" for q, v in values.items())
    program = "\n".join(without(text, QUERY) + [f"compare_target :- {body}.",
                                                 "query(compare_target)."]) + "\n"
    return engines.pb_marginals(program).get("compare_target", 0.0)


def task_map(engines: Engines, case: Case, rng: Random) -> Outcome:
    variant = map_program(case.text, rng)
    if variant is None:
        return Outcome("skip", "no ground probabilistic fact")
    text, _ = variant
    assignment, out, failed = both(engines, lambda: engines.dl(lambda p: p.map(), text),
                                   lambda: engines.pb(["map"], text))
    if failed:
        failed.program = text
        return failed
    pb_values = {key(n): v == "1" for n, v in VALUE_LINE.findall(str(out))}
    dl_values = {key(k): v for k, v in assignment.queries.items()}  # type: ignore[union-attr]
    shown = assignment.to_text()  # type: ignore[union-attr]
    dl_score = assignment_probability(engines, text, dl_values)
    outcome = Outcome("agree", "same values", shown, str(out), text)
    if not close(dl_score, assignment.probability):  # type: ignore[union-attr]
        outcome.status, outcome.note = "differ", (
            f"doorlog's P {assignment.probability!r}, ProbLog scores it {dl_score!r}")  # type: ignore[union-attr]
    elif pb_values != dl_values:
        pb_score = assignment_probability(engines, text, pb_values)
        if close(pb_score, dl_score):
            outcome.note = "tie"
        elif pb_score < dl_score:
            outcome.status = "known difference"
            outcome.note = f"problog not MAP: P {pb_score!r} < doorlog's {dl_score!r}"
        else:
            outcome.status, outcome.note = "differ", (
                f"ProbLog's assignment more probable: {pb_score!r} > {dl_score!r}")
    return outcome


def parse_explain(out: str) -> tuple[dict[str, list[float]], dict[str, float]]:
    """ProbLog's explain: proof probabilities and probability per query."""
    proofs_part, _, probs_part = out.partition("\nProbabilities\n")
    proofs: dict[str, list[float]] = {}
    for line in proofs_part.partition("\nProofs\n")[2].splitlines():
        m = PROOF.match(line.strip())
        if m:
            certain = 0.0 if m.group(2) == "fail" else 1.0
            proofs.setdefault(key(m.group(1)), []).append(float(m.group(3) or certain))
    probabilities = {}
    for line in probs_part.splitlines():
        name, sep, value = line.rpartition(":\t")
        if sep:
            probabilities[key(name)] = float(value)
    return proofs, probabilities


def task_explain(engines: Engines, case: Case, rng: Random) -> Outcome:
    text = "\n".join(without(case.text, EVIDENCE)) + "\n"
    answer, out, failed = both(engines, lambda: engines.dl(lambda p: p.explain(), text),
                               lambda: engines.pb(["explain"], text))
    if failed:
        failed.program = text
        return failed
    pb_proofs, pb_probs = parse_explain(str(out))
    shown = answer.proofs_text() + json.dumps(answer.probabilities)  # type: ignore[union-attr]
    outcome = Outcome("agree", "same proofs", shown, str(out), text)
    problems, notes = [], set()
    for name, p in answer.probabilities.items():  # type: ignore[union-attr]
        name_k = key(name)
        proofs = answer.proofs[name]  # type: ignore[union-attr]
        if name_k not in pb_probs:
            if not close(p, 0.0):
                problems.append(f"{name}: ProbLog has no probability")
            continue
        if not close(p, pb_probs[name_k]):
            problems.append(f"{name}: P {p!r} vs {pb_probs[name_k]!r}")
        if not close(math.fsum(pr.probability for pr in proofs), p):
            problems.append(f"{name}: doorlog's proofs add up to "
                            f"{math.fsum(pr.probability for pr in proofs)!r}, not {p!r}")
        if any((n, not v) in pr.literals for pr in proofs for n, v in pr.literals):
            notes.add("a doorlog proof shows x and \\+x")
        mine = sorted(round(pr.probability, 8) for pr in proofs)
        theirs = sorted(round(pr, 8) for pr in pb_proofs.get(name_k, []))
        if mine != theirs:
            added = math.fsum(pb_proofs.get(name_k, []))
            notes.add("other disjoint cover" if close(added, pb_probs[name_k]) else
                      "ProbLog's proofs do not add up")
    if problems:
        outcome.status, outcome.note = "differ", "; ".join(problems)
    elif notes:
        outcome.note = "; ".join(sorted(notes))
    return outcome


def task_ground(engines: Engines, case: Case, rng: Random) -> Outcome:
    try:
        ground = engines.dl(lambda p: p.ground().to_pl(), case.text)
    except Failed as error:
        return Outcome("doorlog error", "", str(error))
    text = str(ground)
    problems = []
    for side, answers in (("ProbLog", engines.pb_marginals), ("doorlog", lambda t: {
            key(k): v for k, v in engines.dl(lambda p: p.query(), t).items()})):  # type: ignore[attr-defined]
        try:
            got = answers(text)
        except Failed as error:
            problems.append(f"{side} cannot read it: {error}")
            continue
        wrong = [f"{k}: {got.get(k)!r} vs {v!r}" for k, v in case.marginals.items()
                 if not close(got.get(k, 0.0), v, 1e-8)]
        if wrong:
            problems.append(f"read by {side}: " + ", ".join(wrong))
    if problems:
        return Outcome("differ", "; ".join(problems), text, "")
    return Outcome("agree", "same marginals", text, "")


def task_dt(engines: Engines, case: Case, rng: Random) -> Outcome:
    text = dt_program(case.text, rng)
    if text is None:
        return Outcome("skip", "no ground probabilistic fact or ground query")
    strategy, out, failed = both(engines, lambda: engines.dl(lambda p: p.decide(), text),
                                 lambda: engines.pb(["dt"], text))
    if failed:
        failed.program = text
        return failed
    shown = strategy.to_text()  # type: ignore[union-attr]
    found = SCORE.findall(str(out))
    if not found:
        return Outcome("problog error", "no SCORE line", shown, str(out), text)
    pb_u, dl_u = float(found[-1]), strategy.utility  # type: ignore[union-attr]
    if not close(pb_u, dl_u):
        return Outcome("differ", f"utility {dl_u!r} vs {pb_u!r}", shown, str(out), text)
    pb_values = {key(n): v == "1" for n, v in VALUE_LINE.findall(str(out))}
    dl_values = {key(k): v for k, v in strategy.decisions.items()}  # type: ignore[union-attr]
    return Outcome("agree", "same decisions" if pb_values == dl_values else "tie",
                   shown, str(out), text)


def task_sample(engines: Engines, case: Case, rng: Random, n: int = 1000) -> Outcome:
    seed = rng.randrange(1 << 30)
    samples, out, failed = both(
        engines, lambda: engines.dl(lambda p: p.sample(n, seed=seed), case.text),
        lambda: engines.pb(["sample", "-N", str(n), "--seed", str(seed)], case.text))
    if failed:
        return failed
    dl_counts = Counter(key(k) for s in samples for k, v in s.queries.items() if v)  # type: ignore[attr-defined]
    blocks = re.split(r"^-{16}$", str(out), flags=re.MULTILINE)
    pb_counts = Counter(key(ln.strip()[:-1]) for b in blocks for ln in b.splitlines()
                        if ln.strip().endswith("."))
    problems = []
    for side, counts, total in (("doorlog", dl_counts, len(samples)),  # type: ignore[arg-type]
                                ("ProbLog", pb_counts, len(blocks))):
        if total != n:
            problems.append(f"{side}: {total} samples, not {n}")
        for name in sorted(set(counts) | set(case.marginals)):
            p, freq = case.marginals.get(name, 0.0), counts.get(name, 0) / n
            spread = SIGMAS * math.sqrt(p * (1 - p) / n) + 1e-9
            if abs(freq - p) > spread:
                problems.append(f"{side}: {name} {freq:.4f} vs P {p:.4f}")
    summary = json.dumps({"doorlog": dl_counts, "problog": pb_counts, "exact": case.marginals,
                          "n": n})
    if problems:
        sides = {p.split(":")[0] for p in problems}
        status = "differ" if "doorlog" in sides else "problog error"
        return Outcome(status, "; ".join(problems), summary, str(out)[:20000])
    return Outcome("agree", "within tolerance", summary, "")


RUNNERS: dict[str, Callable[[Engines, Case, Random], Outcome]] = {
    "mpe": task_mpe, "map": task_map, "explain": task_explain, "ground": task_ground,
    "dt": task_dt, "sample": task_sample}


# --- the campaign --------------------------------------------------------------------

def cases(engines: Engines, n: int, seed: str, counts: Counter[str]) -> Iterator[Case]:
    """The first ``n`` generated programs both engines answer alike."""
    index = 0
    while counts["kept"] < n and index < 20 * n:  # a broken ProbLog must not loop forever
        text = render(generate(Random(f"{seed}:{index}"), GenConfig()))
        index += 1
        try:
            reference = engines.pb_marginals(text)
            mine = {key(k): v for k, v in engines.dl(lambda p: p.query(), text).items()}  # type: ignore[attr-defined]
        except Failed:
            counts["not accepted by both"] += 1
            continue
        if any(not close(mine.get(k, 0.0), v) for k, v in reference.items()) or any(
                not close(v, reference.get(k, 0.0)) for k, v in mine.items()):
            counts["marginals differ"] += 1
            continue
        counts["kept"] += 1
        yield Case(index - 1, text, reference)


def record(out: Path, task: str, case: Case, outcome: Outcome) -> None:
    folder = out / task / f"{case.index:05d}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "program.pl").write_text(outcome.program or case.text, encoding="utf-8")
    (folder / "doorlog.txt").write_text(outcome.doorlog, encoding="utf-8")
    (folder / "problog.txt").write_text(outcome.problog, encoding="utf-8")
    (folder / "note.txt").write_text(f"{outcome.status}: {outcome.note}\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="programs kept")
    parser.add_argument("--seed", default="tasks")
    parser.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS))
    parser.add_argument("--out", type=Path, default=Path("compare-tasks"))
    parser.add_argument("--problog", default="/tmp/pbvenv/bin/problog")
    parser.add_argument("--timeout", type=float, default=60)
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--max-minutes", type=float, default=None)
    args = parser.parse_args(argv)
    engines = Engines(args.problog, args.timeout)
    runners = dict(RUNNERS, sample=lambda e, c, r: task_sample(e, c, r, args.samples))
    kept: Counter[str] = Counter()
    counts = {task: Counter() for task in args.tasks}
    notes = {task: Counter() for task in args.tasks}
    seconds: Counter[str] = Counter()
    started = time.monotonic()
    for case in cases(engines, args.n, args.seed, kept):
        for task in args.tasks:
            begun = time.monotonic()
            outcome = runners[task](engines, case, Random(f"{args.seed}:{case.index}:{task}"))
            seconds[task] += time.monotonic() - begun
            counts[task][outcome.status] += 1
            notes[task][f"{outcome.status}: {outcome.note.split(':')[0][:60]}"] += 1
            if (outcome.status, outcome.note) not in {("agree", "same values"),
                                                      ("agree", "same proofs"),
                                                      ("agree", "same marginals"),
                                                      ("agree", "same decisions"),
                                                      ("agree", "within tolerance"),
                                                      ("skip", outcome.note)}:
                record(args.out, task, case, outcome)
        if args.max_minutes and time.monotonic() - started > 60 * args.max_minutes:
            break
    summary = {"programs": dict(kept), "seconds": round(time.monotonic() - started),
               "task seconds": {t: round(s) for t, s in seconds.items()},
               "counts": {t: {s: c[s] for s in STATUSES} for t, c in counts.items()},
               "notes": {t: dict(c) for t, c in notes.items()}}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "counts.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    print(json.dumps(summary, indent=1))
    return 0 if all(c["differ"] == 0 for c in counts.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
