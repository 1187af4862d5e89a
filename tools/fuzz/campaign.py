"""A fuzzing campaign over programs: generate, run, judge, shrink, record.

Program ``i`` of seed ``S`` depends only on ``(S, i)``, so any failure is
reproduced by its index.  It is a *generated* program (oracles 1-4; the
third when the enumeration fits its budget of worlds; the fifth, ProbLog, on
every ``problog_every``-th index when ProbLog is installed), a *mutated* one
(a generated program's text, damaged) or a *pathological* one (large on
purpose); the last two get oracles 1, 2 and 4.
"""

from __future__ import annotations

import dataclasses
import random
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from tools.fuzz import oracles
from tools.fuzz.generate import GenConfig, constructs, generate
from tools.fuzz.model import ProgramModel
from tools.fuzz.mutate import mutate, pathological
from tools.fuzz.oracles import Failure
from tools.fuzz.problog import problog_cannot_answer, run_problog
from tools.fuzz.record import Recorder
from tools.fuzz.render import render
from tools.fuzz.runner import Worker, run_cli_process
from tools.fuzz.shrink import Budget, shrink_model, shrink_text
from tools.fuzz.worlds import Expected, TooManyWorlds, Unsupported, expected_answers

API_STEPS = ("api-bdd", "api-ddnnf")
HANG_SHRINK_CALLS = 8
"""A hang costs a whole budget per try, so hangs get few tries (clauses, mostly)."""


@dataclass
class Settings:
    n: int = 1000
    seed: str = "0"
    budget: float = 10.0            # seconds per step before it counts as a hang
    memory_mb: int = 3000
    mix: tuple[float, float] = (0.55, 0.43)  # generated, mutated; the rest pathological
    cli_every: int = 2              # doorlog.cli.main in the worker, every k-th program
    process_every: int = 50         # a real `python -m doorlog.cli` process, every k-th
    max_worlds: int = 1 << 16
    pathological_size: int = 20_000  # the largest pathological program (clauses, depth ...)
    problog: str | None = None      # ProbLog's command line (oracle 5), or None
    problog_every: int = 10         # on generated programs whose index k divides
    problog_timeout: float = 30.0
    hang_check_timeout: float = 60.0  # ProbLog's time on a program doorlog hangs on
    max_seconds: float = 0.0        # stop after this long, whatever n (0: never)
    shard: tuple[int, int] = (0, 1)  # (k, m): only the indices i with i % m == k
    shrink: bool = True
    shrink_calls: int = 300
    shrink_seconds: float = 60.0
    gen: GenConfig = field(default_factory=GenConfig)


@dataclass
class Source:
    kind: str                       # generated, mutated, pathological
    text: str
    model: ProgramModel | None = None
    expected: Expected | None = None
    why_not: str = ""               # why a generated program has no expectation


def make_source(settings: Settings, index: int) -> Source:
    rng = random.Random(f"{settings.seed}:{index}")
    model = generate(rng, settings.gen)
    draw = rng.random()
    if draw < settings.mix[0]:
        source = Source("generated", render(model), model)
        try:
            source.expected = expected_answers(model, settings.max_worlds)
        except TooManyWorlds:
            source.why_not = "worlds"
        except Unsupported as why:
            source.why_not = f"unsupported: {why}"
        return source
    if draw < settings.mix[0] + settings.mix[1]:
        return Source("mutated", mutate(rng, render(model)))
    shape, text = pathological(rng, settings.pathological_size)
    return Source(f"pathological:{shape}", text)


class ProgramChecker:
    """Runs the steps of one program text and judges the replies."""

    def __init__(self, worker: Worker, settings: Settings):
        self.worker = worker
        self.settings = settings

    def run(self, text: str, steps: tuple[str, ...]) -> dict[str, dict]:
        budget = self.settings.budget
        replies = {}
        files = {"program.pl": {"text": text}}
        for step in steps:
            if "hang" in replies.get("roundtrip", {}) or (
                    step.startswith("cli") and "hang" in replies.get("api-bdd", {})):
                continue    # the parse (or the default compiler) already hung
            if step == "roundtrip":
                replies[step] = self.worker.call({"kind": "roundtrip", "text": text}, budget)
            elif step in API_STEPS:
                replies[step] = self.worker.call(
                    {"kind": "api", "text": text, "knowledge": step[4:]}, budget)
            elif step == "cli":
                replies[step] = self.worker.call(
                    {"kind": "cli", "argv": ["query", "program.pl"], "files": files}, budget)
            elif step == "cli-process":
                replies[step] = run_cli_process(["query", "program.pl"], files, budget,
                                                self.settings.memory_mb)
        return replies

    @staticmethod
    def judge(replies: dict[str, dict], expected: Expected | None) -> list[Failure]:
        found: list[Failure] = []
        if "roundtrip" in replies:
            found += oracles.roundtrip(replies["roundtrip"])
        for step in API_STEPS:
            if step in replies:
                found += oracles.no_escape(step, replies[step])
                if expected is not None:
                    found += oracles.enumeration(step, expected, replies[step])
        if all(step in replies for step in API_STEPS):
            found += oracles.compilers(replies["api-bdd"], replies["api-ddnnf"])
        for step in ("cli", "cli-process"):
            if step in replies:
                found += oracles.cli_contract(step, replies[step])
        return found

    def steps_for(self, failure: Failure) -> tuple[str, ...]:
        if failure.oracle == "compilers":
            return API_STEPS
        return (failure.step,)

    def text_fails(self, failure: Failure) -> Callable[[str], bool]:
        steps = self.steps_for(failure)

        def fails(text: str) -> bool:
            found = self.judge(self.run(text, steps), None)
            return any(same_fault(f, failure) for f in found)

        return fails

    def model_fails(self, failure: Failure) -> Callable[[ProgramModel], bool]:
        def fails(model: ProgramModel) -> bool:
            try:
                expected = expected_answers(model, self.settings.max_worlds)
            except Unsupported:
                return False
            found = self.judge(self.run(render(model), (failure.step,)), expected)
            return any(same_fault(f, failure) for f in found)

        return fails

    def problog_fails(self, failure: Failure) -> Callable[[ProgramModel], bool]:
        def fails(model: ProgramModel) -> bool:
            text = render(model)
            run = run_problog(self.settings.problog or "", text, self.settings.problog_timeout)
            reply = self.run(text, ("api-bdd",))["api-bdd"]
            return any(same_fault(f, failure) for f in oracles.problog(run, reply))

        return fails

    def shrink(self, source: Source, failure: Failure, calls: int | None = None) -> str:
        """The smallest program found that fails the same way (``calls`` tries at most;
        by default few for a hang, since each try that still hangs costs the budget)."""
        hang = failure.oracle == "hang"
        if calls is None:
            calls = HANG_SHRINK_CALLS if hang else self.settings.shrink_calls
        budget = Budget(calls, (calls + 1) * self.settings.budget if hang
                        else self.settings.shrink_seconds)
        if failure.oracle == "enumeration" and source.model is not None:
            return render(shrink_model(source.model, self.model_fails(failure), budget))
        if failure.oracle == "problog" and source.model is not None:
            return render(shrink_model(source.model, self.problog_fails(failure), budget))
        return shrink_text(source.text, self.text_fails(failure), budget)


def same_fault(found: Failure, original: Failure) -> bool:
    return (found.oracle, found.step, found.kind) == (original.oracle, original.step,
                                                      original.kind)


def steps_of(settings: Settings, index: int) -> tuple[str, ...]:
    steps = ("roundtrip", *API_STEPS)
    if settings.cli_every and every(settings, index, settings.cli_every):
        steps += ("cli",)
    if settings.process_every and every(settings, index, settings.process_every):
        steps += ("cli-process",)
    return steps


def every(settings: Settings, index: int, k: int) -> bool:
    """Whether program ``index`` is a k-th one of its shard: counted by its place in
    the shard, so that a shard of odd indices still gets its share of every step."""
    return (index // settings.shard[1]) % k == 0


def count_source(counts: Counter, source: Source, replies: dict[str, dict]) -> None:
    counts["programs"] += 1
    counts[source.kind.split(":")[0]] += 1
    if source.kind == "generated":
        for construct in constructs(source.model):
            counts[f"construct: {construct}"] += 1
        if source.expected is not None:
            counts["enumerated"] += 1
            counts["inconsistent evidence"] += source.expected.inconsistent
        elif source.why_not == "worlds":
            counts["too many worlds"] += 1
        else:
            counts["outside the enumerated fragment"] += 1
    counts["parsed"] += replies.get("roundtrip", {}).get("parsed", False)
    counts["answered"] += "answers" in replies.get("api-bdd", {})
    for step, reply in replies.items():
        counts[f"runs: {step}"] += 1
        if "seconds" in reply and "hang" not in reply:
            counts["slowest finished step (ms)"] = max(counts["slowest finished step (ms)"],
                                                       round(reply["seconds"] * 1000))
    counts["usage errors"] += sum(oracles.usage_error(r) for r in replies.values())


def run_programs(settings: Settings, recorder: Recorder,
                 progress: Callable[[int, Counter], None] | None = None) -> Counter:
    """Check programs 0..n-1 of ``settings.seed`` (those of its shard); failures go to
    ``recorder``.  Shards of one seed split its programs between parallel runs."""
    counts: Counter = Counter()
    started = time.monotonic()
    with Worker(settings.memory_mb) as worker:
        checker = ProgramChecker(worker, settings)
        k, m = settings.shard
        for index in range(k, settings.n, m):
            source = make_source(settings, index)
            replies = checker.run(source.text, steps_of(settings, index))
            count_source(counts, source, replies)
            failures = checker.judge(replies, source.expected)
            if settings.problog and source.kind == "generated" and \
                    every(settings, index, settings.problog_every) and "api-bdd" in replies:
                run = run_problog(settings.problog, source.text, settings.problog_timeout)
                counts["runs: problog"] += 1
                counts["problog timeouts"] += run.error == "timeout"
                if oracles.known_problog_failure(run, source.expected):
                    counts["ProbLog rejects or crashes where the enumeration answers"] += 1
                else:
                    failures += oracles.problog(run, replies["api-bdd"])
            if settings.problog and any(f.oracle == "hang" for f in failures) and \
                    problog_cannot_answer(settings.problog, source.text,
                                          settings.hang_check_timeout):
                counts["hangs ProbLog cannot answer either"] += 1
                recorder.add_hard(index, source.text)
                failures = [f for f in failures if f.oracle != "hang"]
            for failure in failures:
                if failure.oracle == "hang":   # the shape tells hangs apart
                    failure.message += f" ({source.kind})"
            hung = False
            for failure in _one_per_fault(failures):
                shrunk = None
                first_hang = failure.oracle == "hang" and not hung
                hung |= failure.oracle == "hang"
                if settings.shrink and recorder.wants_shrink(failure) and (
                        failure.oracle != "hang" or first_hang):
                    shrunk = checker.shrink(source, failure)
                recorder.add(failure, {"index": index, "seed": settings.seed,
                                       "source": source.kind}, source.text, shrunk,
                             {"program.pl": {"text": source.text}})
            counts["seconds"] = round(time.monotonic() - started, 1)
            if progress:
                progress(counts["programs"], counts)
            if settings.max_seconds and counts["seconds"] > settings.max_seconds:
                break
        counts["worker restarts"] = worker.restarts
    return counts


def _one_per_fault(failures: list[Failure]) -> list[Failure]:
    seen: set[tuple] = set()
    out = []
    for failure in failures:
        key = (failure.oracle, failure.step, failure.kind)
        if key not in seen:
            seen.add(key)
            out.append(failure)
    return out


def settings_with(settings: Settings, **changes) -> Settings:
    return dataclasses.replace(settings, **changes)
