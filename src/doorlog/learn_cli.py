"""The learning commands: ``doorlog learn`` (doorlog's own) and ``doorlog lfi`` (ProbLog's).

``doorlog lfi`` takes every option of ``problog lfi`` with its meaning and
prints its result line, ``SCORE [WEIGHTS] [NAMES] ITERATIONS``, so a script
written for ProbLog runs with ``problog`` replaced by ``doorlog``.  Its score
is doorlog's data log-likelihood at the learnt weights (ProbLog's own score
is a likelihood of the evidence left after its evidence propagation: 0.0 for
fully observed data).

``doorlog learn`` writes the learnt program to stdout (a valid program:
``doorlog learn M E > learnt.pl``) or to ``-o``; its summary goes to stderr,
or to stdout when the program went to a file.  Impossible examples are left
out with a warning naming them (``--strict``: an error).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
from collections.abc import Callable
from contextlib import AbstractContextManager as ContextManager
from contextlib import nullcontext
from types import MappingProxyType
from typing import TextIO

from doorlog.errors import UsageError
from doorlog.files import check_writable, write_atomically
from doorlog.kc.circuit import compilers
from doorlog.output import format_results
from doorlog.progress import Progress

PROBLOG_COMPILERS = MappingProxyType({"sdd": "bdd", "sddx": "bdd"})
"""ProbLog's knowledge compilers that doorlog does not have, and the one it uses instead."""


def add_learn(commands: argparse._SubParsersAction,
              types: dict[str, Callable]) -> argparse.ArgumentParser:
    """``doorlog learn``; ``types`` holds the CLI's argparse types by name."""
    learn = commands.add_parser("learn", help="learn t(...) parameters from examples (EM)")
    learn.add_argument("model", help="ProbLog program with t(...) parameters")
    learn.add_argument("examples", help="evidence file, examples separated by --- lines "
                       "(or a format an application reads; see below)")
    learn.add_argument("-o", "--output", help="write the learnt program here (default: "
                       "stdout, and the summary to stderr)")
    learn.add_argument("--max-iter", "-n", type=types["non_negative_int"], default=1000)
    learn.add_argument("--min-improvement", "-d", type=_min_improvement(types), default=1e-10,
                       help="stop when the log-likelihood improves by less (default 1e-10; "
                       "-inf: run all --max-iter iterations)")
    learn.add_argument("--seed", "-s", type=int, default=0, help="seed for t(_) starts")
    learn.add_argument("--knowledge", "-k", choices=compilers(),
                       help="knowledge compiler (default: bdd; an application may choose "
                       "its own)")
    learn.add_argument("--strict", action="store_true",
                       help="an impossible example is an error (default: left out, with a "
                       "warning)")
    learn.add_argument("--skip-inconsistent", action="store_true",
                       help="leave out impossible examples (the default; kept for scripts)")
    learn.add_argument("--columns", action="store_true", help="EXAMPLES is a table with one "
                       "column per observed atom, values true/false/empty (Parquet or CSV)")
    learn.add_argument("--chunk-size", type=types["positive_int"], help="read the examples "
                       "this many at a time (repeated examples are then named by their first)")
    cluster = learn.add_mutually_exclusive_group()
    cluster.add_argument("--scheduler", metavar="ADDRESS", help="run the E-step on the Dask "
                         "cluster of this scheduler (needs doorlog[distributed])")
    cluster.add_argument("--workers", type=types["positive_int"], metavar="N", help="run the "
                         "E-step on a local Dask cluster of N worker processes (needs "
                         "doorlog[distributed])")
    learn.add_argument("--json", action="store_true", help="print a JSON summary")
    learn.add_argument("--quiet", "-q", action="store_true",
                       help="no progress and no summary (warnings still)")
    learn.set_defaults(run=_learn, learn_formats={})
    return learn


def _min_improvement(types: dict[str, Callable]) -> Callable[[str], float]:
    """A number of 0 or more, or ``-inf`` (never stop early)."""
    def parse(text: str) -> float:
        return -math.inf if text.strip().lower() in ("-inf", "-infinity") else (
            types["non_negative_float"](text))
    return parse


def add_lfi(commands: argparse._SubParsersAction, types: dict[str, Callable]) -> None:
    """``doorlog lfi``: ``problog lfi``'s options and output."""
    lfi = commands.add_parser("lfi", help="learning from interpretations, as problog lfi")
    lfi.add_argument("model")
    lfi.add_argument("examples", nargs="+")
    lfi.add_argument("-s", dest="seed", type=int, default=None,
                     help="the seed to use when sampling initial values")
    lfi.add_argument("-n", dest="max_iter", type=types["non_negative_int"], default=10000)
    lfi.add_argument("-d", dest="min_improv", type=types["non_negative_float"], default=1e-10)
    lfi.add_argument("-O", "--output-model", help="write the learnt model to this file")
    lfi.add_argument("-o", "--output", help="write the result line to this file")
    lfi.add_argument("--logger", help="write the log to this file (default: stderr)")
    lfi.add_argument("-k", "--knowledge", default="sdd",
                     choices=sorted({*compilers(), *PROBLOG_COMPILERS}),
                     help="knowledge compiler (ProbLog's sdd and sddx: doorlog's bdd)")
    lfi.add_argument("--logspace", action="store_true",
                     help="accepted: doorlog always evaluates in log space")
    lfi.add_argument("-l", "--leak-probabilities", dest="leak", type=types["probability"],
                     help="add every atom observed true with this probability")
    lfi.add_argument("--propagate-evidence", action="store_true", default=True,
                     help="accepted (the default)")
    lfi.add_argument("--dont-propagate-evidence", action="store_true", help="accepted")
    normalize = lfi.add_mutually_exclusive_group()
    normalize.add_argument("--normalize", dest="normalize", action="store_true", default=True,
                           help="normalise annotated disjunction weights (default)")
    normalize.add_argument("--nonormalize", dest="normalize", action="store_false",
                           help="do not normalise annotated disjunction weights")
    lfi.add_argument("-v", "--verbose", action="count", default=0)
    lfi.add_argument("-a", "--arg", dest="args", action="append", default=[],
                     help="an argument for the program's cmd_args/1")
    lfi.set_defaults(run=_lfi)


def _learn(args: argparse.Namespace) -> int:
    from doorlog.lfi import learn

    reader = args.learn_formats.get(pathlib.PurePath(args.examples).suffix.lower())
    if reader is not None and not args.columns:
        return reader(args)
    from doorlog.lfi.sources import example_source

    if args.output:
        check_writable(args.output)
    examples = example_source(args.examples, args.columns, args.chunk_size,
                              stream=args.workers is not None or args.scheduler is not None)
    progress = Progress("EM", unit="it", quiet=args.quiet)
    with _cluster(args) as client:
        result = learn(args.model, examples, max_iter=args.max_iter,
                       min_improvement=args.min_improvement, seed=args.seed,
                       knowledge=args.knowledge or "bdd", strict=args.strict, client=client,
                       progress=lambda i, ll: progress.update(i, f"log-likelihood {ll!r}"))
    progress.close()
    for skipped in result.skipped:
        print(f"Warning: example {skipped.example} left out: it is impossible "
              f"({skipped.reason})", file=sys.stderr)
    if args.output:
        write_atomically(args.output, result.program_text)
    if args.json:
        summary = {"log_likelihood": result.log_likelihood, "iterations": result.iterations,
                   "weights": result.weights, "log_likelihoods": result.log_likelihoods,
                   "unsupported": result.unsupported,
                   "skipped": [{"example": s.example, "reason": s.reason}
                               for s in result.skipped],
                   "compile_seconds": result.compile_seconds,
                   "iteration_seconds": result.iteration_seconds}
        sys.stdout.write(json.dumps(summary, indent=1) + "\n")
        return 0
    if not args.output:
        sys.stdout.write(result.program_text)
        sys.stdout.write("\n" if not result.program_text.endswith("\n") else "")
    if not args.quiet:
        _summary(result, sys.stdout if args.output else sys.stderr)
    return 0


def _cluster(args: argparse.Namespace) -> ContextManager:
    """The cluster's client, or None in one process (without importing Dask's side,
    or numpy, which a small job does not need)."""
    if args.scheduler is None and args.workers is None:
        return nullcontext()
    from doorlog.lfi.distributed import cluster_client

    return cluster_client(args.scheduler, args.workers)


def _summary(result, stream: TextIO) -> None:
    stream.write(format_results(result.weights))
    for name in result.unsupported:
        stream.write(f"no support (value kept): {name}\n")
    if result.skipped:
        stream.write(f"skipped {len(result.skipped)} impossible examples: "
                     f"{', '.join(s.example for s in result.skipped)}\n")
    stream.write(f"log-likelihood: {result.log_likelihood!r}\n"
                 f"iterations: {result.iterations}\n")


def _lfi(args: argparse.Namespace) -> int:
    from doorlog.lfi import learn, read_examples
    from doorlog.lfi.parameters import annotated_head
    from doorlog.loader import load_text
    from doorlog.program import Program

    for path in (args.output, args.output_model, args.logger):
        if path:
            check_writable(path)
    program = Program.from_file(args.model, args.args)
    examples = [e for path in args.examples for e in read_examples(path)]
    if args.leak is not None:
        load_text(program.db, _leak_facts(examples, args.leak), "<leak probabilities>", None)
    log = _Log(args.logger, args.verbose)
    try:
        if not examples:
            log.write("WARNING", "no examples specified")
            raise UsageError("No examples to learn from")
        log.write("INFO", f"Number of examples: {len(examples)}", level=1)
        result = learn(program, examples, max_iter=args.max_iter,
                       min_improvement=args.min_improv,
                       seed=args.seed, knowledge=PROBLOG_COMPILERS.get(args.knowledge,
                                                                       args.knowledge),
                       normalize=args.normalize, stop="weights",
                       progress=lambda i, ll: log.write(
                           "INFO", f"Score after iteration {i}: {ll!r}", level=1))
        for skipped in result.skipped:
            log.write("WARNING", f"Ignoring example {skipped.example}: {skipped.reason}")
    finally:
        log.close()
    if args.output_model:
        write_atomically(args.output_model, result.program_text)
    weights = [round(p.value, 8) for p in result.parameters]
    names = ", ".join(annotated_head(p) for p in result.parameters)
    line = f"{result.log_likelihood!r} {weights} [{names}] {result.iterations}\n"
    if args.output:
        write_atomically(args.output, line)
    else:
        sys.stdout.write(line)
    return 0


def _leak_facts(examples, leak: float) -> str:
    """ProbLog's leak probabilities: every atom some example observes true becomes
    (also) a probabilistic fact with probability ``leak``."""
    atoms = dict.fromkeys(str(atom) for e in examples for atom, value in e.observations
                          if value)
    return "".join(f"{leak!r}::{atom}.\n" for atom in atoms)


class _Log:
    """ProbLog's log lines, ``[LEVEL] message``: warnings always, information
    with ``-v``; to ``--logger``'s file, or stderr."""

    def __init__(self, path: str | None, verbose: int):
        self.verbose = verbose
        self._lines: list[str] = []
        self._path = path

    def write(self, level_name: str, message: str, level: int = 0) -> None:
        if self.verbose < level:
            return
        line = f"[{level_name}] {message}\n"
        if self._path is None:
            sys.stderr.write(line)
        else:
            self._lines.append(line)

    def close(self) -> None:
        if self._path is not None:
            write_atomically(self._path, "".join(self._lines))
