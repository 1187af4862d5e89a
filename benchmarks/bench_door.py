#!/usr/bin/env python3
"""Run the door pipeline with doorlog and with ProbLog 2 on the same theory and splits.

Why: the paper's relational pipeline is EM on 30 training doors, then MAP
queries on 30 test doors.  ProbLog 2.3 needs minutes for it, so this script
keeps two claims honest side by side: doorlog's speed (``doorlog experiment``
end to end, and ``doorlog learn`` against ``problog lfi`` on each split) and
its correctness (the same learnt weights after the same EM iterations from
the same starts, and the same test-door probabilities).

Both learners get the same files: the theory with each ``t(_)`` replaced by
``t(p)``, p doorlog's start for the seed (ProbLog's are random), and the
training doors as evidence by doorlog's ``evidence_atoms``, less the features
``DoorModel.fit`` leaves unobserved (doors contradicting a hard rule).  What
ProbLog cannot express -- smoothing after EM (Laplace, ``pseudo_count/3``),
unobserving features of an impossible test door -- is kept out: weights are
compared unsmoothed, and a test door's ProbLog evidence is doorlog's for it.

    python3 benchmarks/bench_door.py                     # 1 split, 3 EM iterations
    python3 benchmarks/bench_door.py --splits 2 --iterations 5 --problog-timeout 600
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import shutil
import signal
import statistics
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "benchmarks"), str(ROOT / "src")]
from bench_inference import DEFAULT_PROBLOG, Run, measure, parse_problog  # noqa: E402

from doorlog.door.counting import TIE_TOLERANCE  # noqa: E402
from doorlog.door.data import ACTION_POINTS, ACTIONS, load_doors  # noqa: E402
from doorlog.door.model import DoorModel  # noqa: E402
from doorlog.door.splits import random_splits  # noqa: E402
from doorlog.door.supports import evidence_atoms  # noqa: E402
from doorlog.door.theories import theory_path  # noqa: E402
from doorlog.errors import DoorlogError  # noqa: E402
from doorlog.grounding.arithmetic import evaluate  # noqa: E402
from doorlog.grounding.clausedb import ClauseDB, is_learnable  # noqa: E402
from doorlog.lfi.parameters import find_parameters  # noqa: E402
from doorlog.loader import load_file  # noqa: E402
from doorlog.program import Program  # noqa: E402

DATA = ROOT / "data" / "doors.csv"
AGREE = 1e-6
ENV = {"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"}


@dataclass
class Result:
    """One theory on one split: both learners, the weight and test-query comparisons."""

    theory: str
    split: int
    ours: Run
    theirs: Run | None = None
    max_all: float | None = None
    max_moved: float | None = None
    notes: list[str] = field(default_factory=list)
    queries: Run | None = None
    max_test: float | None = None
    map_agree: str = "–"


def with_starts(theory: str, seed: int) -> str:
    """The theory's text with each ``t(_)`` replaced by ``t(p)``, p doorlog's start."""
    source = theory_path(theory).read_text(encoding="utf-8")
    parameters, _ = find_parameters(Program.from_file(theory_path(theory)).db, seed)
    offsets = [0, *itertools.accumulate(len(line) + 1 for line in source.split("\n"))]
    spans = []
    for p in parameters.values():
        start = offsets[p.location.line - 1] + p.location.column - 1
        if not source.startswith("t(_)", start):
            raise SystemExit(f"{theory}: expected t(_) at {p.location}, not an explicit start")
        spans.append((start, p.value))
    for start, value in sorted(spans, reverse=True):
        source = f"{source[:start]}t({value!r}){source[start + 4:]}"
    return source


def training_evidence(theory: str, train: list, seed: int) -> str:
    """The examples DoorModel.fit learns from, as an evidence file.

    A zero-iteration fit finds the training doors that contradict the theory
    (``summary_.repaired``): fit learns from them with those features unobserved.
    """
    repaired = DoorModel(theory, max_iter=0, seed=seed).fit(train).summary_.repaired
    blocks = []
    for door in train:
        dropped = repaired.get(door.id, ())
        blocks.append("\n".join(evidence_lines(
            (a, v) for a, v in evidence_atoms(door, with_labels=True)
            if a.split("(", 1)[0] not in dropped)))
    return "\n---\n".join(blocks) + "\n"


def evidence_lines(atoms) -> list[str]:
    return [f"evidence({atom}, {'true' if value else 'false'})." for atom, value in atoms]


def weights(path: Path) -> list[tuple[str, float]]:
    """(clause, probability) of each annotated clause in program order, by doorlog's parser
    (``t(p)`` gives p), so both tools' output files are read the same way."""
    db = ClauseDB()
    load_file(db, path)
    return [(f"{c.head} :- {c.body}",
             float(evaluate(c.probability.args[0] if is_learnable(c.probability)
                            else c.probability, c.location)))
            for c in db.clauses if c.probability is not None]


def compare_weights(result: Result, folder: Path) -> None:
    """Max |difference| over all weights, and over those ProbLog moved from their start
    (ProbLog keeps a weight no example supports at its start value)."""
    ours, theirs, start = (weights(folder / f) for f in ("doorlog.pl", "problog.pl", "start.pl"))
    if [k for k, _ in ours] != [k for k, _ in theirs] or len(ours) != len(start):
        result.notes.append("the learnt programs do not have the same clauses")
        return
    rows = [(abs(o - t), k, o, t, s)
            for (k, o), (_, t), (_, s) in zip(ours, theirs, start, strict=True)]
    result.max_all = max(r[0] for r in rows)
    result.max_moved = max((r[0] for r in rows if abs(r[3] - r[4]) > 1e-12), default=0.0)
    bad = sorted((r for r in rows if r[0] > AGREE), reverse=True)
    kept = [r for r in bad if abs(r[3] - r[4]) <= 1e-12]
    if bad:
        d, k, o, t, s = bad[0]
        result.notes.append(
            f"{len(bad)} of {len(rows)} weights differ by > {AGREE:g}, {len(kept)} of them "
            f"where ProbLog kept the start value; worst `{k}`: doorlog {o:.6g}, "
            f"ProbLog {t:.6g}, start {s:.6g}")


def repeated(cmd: list[str], args: argparse.Namespace, env: dict[str, str] = ENV) -> Run:
    """A doorlog command in ``--repeat`` fresh processes (no warm caches): median seconds,
    max peak MB, the range in ``message``; the first failed run instead, if any."""
    runs = []
    for _ in range(args.repeat):
        run, _ = measure(cmd, env, args.timeout)
        if run.status != "ok":
            return run
        runs.append(run)
    seconds = [r.seconds for r in runs]
    return Run("ok", statistics.median(seconds), max(r.peak_mb for r in runs),
               message=f"{min(seconds):.1f}–{max(seconds):.1f}")


def doorlog_learn(folder: Path, args: argparse.Namespace) -> Run:
    return repeated([sys.executable, "-m", "doorlog.cli", "learn", str(folder / "start.pl"),
                     str(folder / "train.ev"), "-o", str(folder / "doorlog.pl"), "--max-iter",
                     str(args.iterations), "--min-improvement=-inf", "--json"], args)


def problog_lfi(folder: Path, args: argparse.Namespace) -> Run:
    """``problog lfi`` for exactly K iterations (``-d -1e300`` disables its own stop test)."""
    cmd = [*args.problog, "lfi", str(folder / "start.pl"), str(folder / "train.ev"), "-O",
           str(folder / "problog.pl"), "-n", str(args.iterations), "-d=-1e300", *args.k]
    return measure(cmd, dict(os.environ), args.problog_timeout)[0]


def argmax(probabilities: list[float]) -> int:
    """doorlog's MAP rule: the first of the classes within TIE_TOLERANCE of the best."""
    top = max(probabilities)
    return next(i for i, p in enumerate(probabilities) if p >= top - TIE_TOLERANCE)


def test_queries(result: Result, folder: Path, test: list, args: argparse.Namespace) -> None:
    """ProbLog on its learnt model, one process per test door and query: P(action | features),
    then P(point | features, MAP action).  Compared with doorlog on the same model and
    evidence; the MAP answers also with doorlog's own K-iteration model."""
    same = DoorModel.from_file(folder / "problog.pl").predict_doors(test)
    own = DoorModel.from_file(folder / "doorlog.pl").predict_doors(test)
    model, path = (folder / "problog.pl").read_text(encoding="utf-8"), folder / "query.pl"
    seconds, worst, worst_own, actions, points = 0.0, 0.0, (0.0, ""), 0, 0
    for door, ref, mine in zip(test, same, own, strict=True):
        evidence = [(a, v) for a, v in evidence_atoms(door)
                    if a.split("(", 1)[0] not in ref.unobserved]
        given = evidence + [(f"action({a})", a == ref.action) for a in ACTIONS]
        answers: list[float] = []
        for atoms, names in ((evidence, ACTIONS), (given, ACTION_POINTS)):
            queries = [f"{'action' if names is ACTIONS else 'action_point'}({n})" for n in names]
            path.write_text(model + "\n".join(evidence_lines(atoms)
                                              + [f"query({q})." for q in queries]) + "\n")
            run, out = measure([*args.problog, str(path), "--format", "prolog", *args.k],
                               dict(os.environ), args.problog_timeout)
            if run.status != "ok":
                result.queries = run
                result.notes.append(f"test queries stopped at door {door.id}: {run.message}")
                return
            seconds += run.seconds
            got = parse_problog(out)
            answers += [got.get(q, math.nan) for q in queries]
        expected = ([ref.action_probabilities[a] for a in ACTIONS]
                    + [ref.point_probabilities[p] for p in ACTION_POINTS])
        worst = max(worst, *(abs(x - y) for x, y in zip(expected, answers, strict=True)))
        worst_own = max(worst_own, (max(abs(mine.action_probabilities[a] - answers[i])
                                        for i, a in enumerate(ACTIONS)), door.id))
        actions += ACTIONS[argmax(answers[:len(ACTIONS)])] == mine.action
        points += ACTION_POINTS[argmax(answers[len(ACTIONS):])] == mine.action_point
    result.queries = Run("ok", seconds, message=f"{2 * len(test)} runs")
    result.max_test, result.map_agree = worst, f"{actions}/{len(test)}, {points}/{len(test)}"
    if worst_own[0] > AGREE:
        result.notes.append(f"P(action) of ProbLog's and doorlog's own learnt models differ by "
                            f"up to {worst_own[0]:.3g} (door {worst_own[1]})")


def bench_split(theory: str, number: int, train: list, test: list,
                args: argparse.Namespace, workdir: Path) -> Result:
    folder = workdir / f"{theory}_{number}"
    folder.mkdir()
    (folder / "start.pl").write_text(with_starts(theory, args.seed), encoding="utf-8")
    (folder / "train.ev").write_text(training_evidence(theory, train, args.seed))
    result = Result(theory, number, doorlog_learn(folder, args))
    if args.problog:
        result.theirs = problog_lfi(folder, args)
        if result.theirs.status != "ok":
            result.notes.append(f"problog lfi: {result.theirs.message}")
    if result.ours.status == "ok" and result.theirs and result.theirs.status == "ok":
        compare_weights(result, folder)
        try:
            if not args.no_queries:
                test_queries(result, folder, test, args)
        except DoorlogError as error:  # a test door impossible even with no feature observed
            result.notes.append(f"test queries: {error}")
    return result


def experiment(args: argparse.Namespace, workdir: Path) -> tuple[Run, dict]:
    """``doorlog experiment`` (every method, 5 splits, EM to convergence), end to end."""
    out = workdir / "experiment.json"
    run = repeated([sys.executable, "-m", "doorlog.cli", "experiment", "--data", str(args.data),
                    "--seed", str(args.seed), "--json", str(out)], args)
    return run, json.loads(out.read_text())["methods"] if run.status == "ok" else {}


def cell(run: Run | None, memory: bool = True) -> str:
    """Seconds (and peak MB) of a run, or why there are none."""
    if run is None or run.status != "ok":
        return {None: "–", "timeout": "> timeout"}.get(run and run.status, "error")
    mb = "" if math.isnan(run.peak_mb) or not memory else f" ({run.peak_mb:.0f} MB)"
    return f"{run.seconds:.2f}{mb}"


def number(value: float | None) -> str:
    return "–" if value is None else f"{value:.1e}"


def report(exp: tuple[Run, dict] | None, results: list[Result], args: argparse.Namespace) -> str:
    """The Markdown tables: doorlog experiment, then one row per theory and split, then notes."""
    lines = []
    if exp is not None:
        run, methods = exp
        per = [f"{methods[m]['seconds']:.1f}" if m in methods else "–"
               for m in ("door_paper", "door")]
        lines += [f"| `doorlog experiment` (5 splits, all methods) | median s of {args.repeat} "
                  "| range s | door_paper s | door s |", "|---|---|---|---|---|",
                  f"| fresh process, EM to convergence | {cell(run)} | {run.message or '–'} | "
                  f"{per[0]} | {per[1]} |", ""]
    k = args.iterations
    lines += [f"| theory | split | doorlog learn s, {k} it. (median of {args.repeat}) | "
              f"ProbLog lfi s, {k} it. | ratio | max abs Δ weight | max abs Δ, weights ProbLog "
              "moved | ProbLog test queries s | max abs Δ test P (same model) | "
              "MAP agree (action, point) |", "|" + "---|" * 10]
    for r in results:
        ratio = (f"{r.theirs.seconds / r.ours.seconds:.1f}"
                 if r.theirs and r.theirs.status == r.ours.status == "ok" else "–")
        queries = cell(r.queries, False) + (
            f" ({r.queries.message})" if r.queries and r.queries.status == "ok" else "")
        lines.append(f"| {r.theory} | {r.split} | {cell(r.ours)} | {cell(r.theirs)} | {ratio} | "
                     f"{number(r.max_all)} | {number(r.max_moved)} | {queries} | "
                     f"{number(r.max_test)} | {r.map_agree} |")
    notes = [f"* {r.theory}, split {r.split}: {n}" for r in results for n in r.notes]
    return "\n".join(lines + ([""] + notes if notes else []))


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add = parser.add_argument
    add("--splits", type=int, default=1, help="first N splits of the experiment (default 1)")
    add("--theories", nargs="+", default=["door_paper", "door"])
    add("--iterations", "-K", type=int, default=3, help="EM iterations for both (default 3)")
    add("--seed", type=int, default=0, help="of the splits and the starts (default 0)")
    add("--data", type=Path, default=DATA)
    add("--repeat", type=int, default=3, help="doorlog runs, median reported (default 3)")
    add("--timeout", type=float, default=300, help="per doorlog run, s (default 300)")
    add("--problog", default=str(DEFAULT_PROBLOG), help="ProbLog's command ('' for none)")
    add("--problog-timeout", type=float, default=300, help="per ProbLog run, s (default 300)")
    add("--problog-knowledge", default="ddnnf", help="ProbLog's -k (default ddnnf; '' for its "
        "SDD default, which does not finish here and takes GBs)")
    add("--no-experiment", action="store_true", help="skip timing doorlog experiment")
    add("--no-queries", action="store_true", help="skip ProbLog's test-door queries")
    args = parser.parse_args(argv)
    found = args.problog and shutil.which(args.problog)
    if args.problog and not found:
        print(f"note: ProbLog ({args.problog}) not found; its columns are –", file=sys.stderr)
    args.problog = [found] if found else None
    args.k = ["-k", args.problog_knowledge] if args.problog_knowledge else []
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so measure() kills its child
    doors = load_doors(args.data)
    by_id = {door.id: door for door in doors}
    results = []
    with tempfile.TemporaryDirectory(prefix="doorlog-bench-door-") as tmp:
        exp = None if args.no_experiment else experiment(args, Path(tmp))
        for split in random_splits(doors, args.splits, seed=args.seed):
            for theory in args.theories:
                results.append(bench_split(theory, split.number, [by_id[i] for i in split.train],
                                           [by_id[i] for i in split.test], args, Path(tmp)))
                print("  " + report(None, results[-1:], args).splitlines()[2],
                      file=sys.stderr, flush=True)
    print(report(exp, results, args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
