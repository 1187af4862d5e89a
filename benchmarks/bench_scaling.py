#!/usr/bin/env python3
"""Issue 12's scaling pathologies: doorlog before and after a change, beside ProbLog 2.3.

Why: each family below once grew much faster than its size (quadratic,
cubic or exponential where ProbLog is linear), and each fix claims a
figure.  Two doorlog source trees (``--before``, e.g. a ``git worktree`` of an
older commit, and ``--after``, this checkout by default) and ProbLog run the
same generated programs in fresh processes (start-up included, as in
``bench_inference.py``, whose measuring code this reuses); a tool is dropped
from a family after its first timeout.  Answers are compared atom by atom
with ProbLog's (and with the other tree's where ProbLog gave none).

    git worktree add /tmp/before a43a27b
    python3 benchmarks/bench_scaling.py --before /tmp/before/src
    python3 benchmarks/bench_scaling.py --family chain --sizes 1000 10000 --no-problog

The families (``--family``): the issue's probabilistic ``chain``,
``member`` over a list fact, deterministic ``sumlist``, tools/fuzz/BUGS.md B1's
``findall`` rule (size: the number of ``d`` facts), B15's ``rulechain``, B20's
two reproducers (``b20``, size: the reproducer's number), B23's reproducer
(``b23``), the chain with its top observed (``evidence_chain``), B25's
reproducer (``b25``, a formula the BDD finds easy and the d-DNNF hard: run it
with ``--knowledge ddnnf``), a chain of alternatives ``(s(N) ; e(N)), p(M)``
with its top observed false (``or_chain``), and the ``../shared/bench/gen.py`` families
(``grid``, ``ladder``, ``smokers``, ``nb``) at a few sizes.  ``--knowledge``
picks the compiler doorlog is asked for (``-k``); ProbLog runs its default.
"""

from __future__ import annotations

import argparse
import compileall
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_inference import (  # noqa: E402
    DEFAULT_GEN,
    DOORLOG,
    Run,
    cell,
    compare,
    compile_bytecode,
    generate,
    parse_json,
    parse_problog,
    problog_command,
    run_tool,
)

ROOT = Path(__file__).resolve().parents[1]


def chain(k: int) -> str:
    return (f"0.99::s(N) :- between(1, {k}, N).\np(0).\n"
            f"p(N) :- N > 0, s(N), M is N-1, p(M).\nquery(p({k})).\n")


LISTS = ":- use_module(library(lists)).\n"


def member(n: int) -> str:
    return LISTS + (f"l([{', '.join(map(str, range(n)))}]).\n"
            f"q :- l(L), member(X, L), X > {n - 2}.\nquery(q).\n")


def sumlist(n: int) -> str:
    return LISTS + f"q :- numlist(1, {n}, L), sum_list(L, S), S > 0.\nquery(q).\n"


def findall(n: int) -> str:
    return (" ".join(f"d({i})." for i in range(1, n + 1))
            + "\n0.05::b(X) :- d(X).\n0.25::c(X) :- d(X).\n"
            "0.25::g :- c(X), findall(Y, b(Y), L).\nquery(g).\n")


def rulechain(n: int) -> str:
    return "".join(f"p{i} :- p{i + 1}.\n" for i in range(n)) + f"0.5::p{n}.\nquery(p0).\n"


def b20(number: int) -> str:
    """tools/fuzz/BUGS.md B20's reproducer ``B20-s2-000NN.pl``; no size, only its number."""
    return (ROOT / "tools" / "fuzz" / "bugs" / f"B20-s2-{number:05d}.pl").read_text()


def b23(_: int) -> str:
    """tools/fuzz/BUGS.md B23's reproducer (no size): evidence closes an endless body."""
    return (ROOT / "tools" / "fuzz" / "bugs" / "B23-s7-22619.pl").read_text()


def b25(_: int) -> str:
    """tools/fuzz/BUGS.md B25's reproducer (no size): the BDD's formula, the d-DNNF's trap."""
    return (ROOT / "tools" / "fuzz" / "bugs" / "B25-s8-43476.pl").read_text()


def evidence_chain(k: int) -> str:
    """The probabilistic chain with its top observed: the evidence forces every link."""
    return (f"0.99::s(N) :- between(1, {k}, N).\np(0).\n"
            f"p(N) :- N > 0, s(N), M is N-1, p(M).\nevidence(p({k})).\nquery(s(1)).\n")


def or_chain(k: int) -> str:
    """A recursion after a choice of alternatives, its top observed false."""
    return (f"0.5::s(N) :- between(1, {k}, N).\n0.5::e(N) :- between(1, {k}, N).\n"
            f"p(N) :- N > {k}.\np(N) :- N =< {k}, (s(N) ; e(N)), M is N + 1, p(M).\n"
            "evidence(\\+p(1)).\nquery(s(1)).\n")


FAMILIES: dict[str, tuple[Callable[[int], str] | None, list[int]]] = {
    "chain": (chain, [300, 1000, 3000, 10000]),
    "member": (member, [80, 300, 1000, 10000]),
    "sumlist": (sumlist, [1000, 10000]),
    "findall": (findall, [3, 4, 6, 8]),
    "rulechain": (rulechain, [1000, 3000, 9000]),
    "b20": (b20, [11, 16]),
    "b23": (b23, [1]),
    "evidence_chain": (evidence_chain, [1000, 10000]),
    "b25": (b25, [1]),
    "or_chain": (or_chain, [300, 1000, 10000]),
    "grid": (None, [4, 5]),
    "ladder": (None, [14, 40]),
    "smokers": (None, [22, 30]),
    "nb": (None, [100, 1000]),
}
"""Each family's program (None: written by gen.py) and default sizes."""

TOOLS = ("before", "after", "problog")


def program_file(family: str, size: int, gen: Path, workdir: Path) -> Path:
    """The family's program at ``size``, written into ``workdir``."""
    text_of = FAMILIES[family][0]
    if text_of is None:
        return generate(gen, workdir, family, size)
    path = workdir / f"{family}_{size}.pl"
    path.write_text(text_of(size), encoding="utf-8")
    return path


def doorlog_env(src: Path) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(src))


def bench_family(family: str, sizes: list[int], args: argparse.Namespace,
                 problog: list[str] | None, workdir: Path) -> list[list[str]]:
    """The table rows of one family; each tool is dropped after its first timeout."""
    commands = {"before": (DOORLOG, doorlog_env(args.before)),
                "after": (DOORLOG, doorlog_env(args.after)),
                "problog": (problog, dict(os.environ))}
    dropped: set[str] = {tool for tool, (cmd, _) in commands.items() if cmd is None}
    skipped = Run("timeout", message="skipped after a smaller size timed out")
    rows = []
    for size in sizes:
        path = program_file(family, size, args.gen, workdir)
        runs: dict[str, Run | None] = {}
        for tool, (cmd, env) in commands.items():
            if cmd is None:
                runs[tool] = None
                continue
            if tool in dropped:
                runs[tool] = skipped
                continue
            is_problog = tool == "problog"
            runs[tool] = run_tool(
                [*cmd, str(path), "--format", "prolog" if is_problog else "json"]
                if is_problog else [*cmd, "query", str(path), "--format", "json",
                                     "-k", args.knowledge],
                env, args.timeout, args.repeat, parse_problog if is_problog else parse_json)
            if runs[tool].status == "timeout":
                dropped.add(tool)
            elif runs[tool].status == "error":
                print(f"note: {tool} failed on {family} {size}: {runs[tool].message}",
                      file=sys.stderr)
        after = runs["after"] and runs["after"].answers
        reference = (runs["problog"] and runs["problog"].answers) or (
            runs["before"] and runs["before"].answers)
        row = [family, str(size)] + [c for tool in TOOLS for c in cell(runs[tool])]
        rows.append(row + [compare(after, reference)])
        print("  | " + " | ".join(rows[-1]) + " |", file=sys.stderr, flush=True)
    return rows


def markdown(rows: list[list[str]]) -> str:
    header = ["family", "size", "before s", "before MB", "after s", "after MB",
              "ProbLog s", "ProbLog MB", "answers agree"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in rows])


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", nargs="+", choices=list(FAMILIES), default=list(FAMILIES))
    parser.add_argument("--sizes", nargs="+", type=int, help="instead of each family's own")
    parser.add_argument("--before", type=Path, default=Path("/tmp/before/src"),
                        help="src/ of the doorlog tree to compare against")
    parser.add_argument("--after", type=Path, default=ROOT / "src",
                        help="src/ of the doorlog tree measured (default: this one)")
    parser.add_argument("--gen", type=Path, default=DEFAULT_GEN)
    parser.add_argument("--problog", help="ProbLog command (default: /tmp/pbvenv/bin/problog)")
    parser.add_argument("--no-problog", action="store_true")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per tool and size (median)")
    parser.add_argument("--knowledge", choices=["bdd", "ddnnf"], default="bdd",
                        help="the compiler doorlog is asked for (default: bdd)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    for tree in (args.before, args.after):
        if not (tree / "doorlog").is_dir():
            print(f"error: no doorlog package in {tree}", file=sys.stderr)
            return 1
    compile_bytecode()
    compileall.compile_dir(args.before / "doorlog", quiet=1)
    problog = None if args.no_problog else problog_command(args.problog)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for family in args.family:
            rows += bench_family(family, args.sizes or FAMILIES[family][1], args, problog,
                                 Path(tmp))
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
