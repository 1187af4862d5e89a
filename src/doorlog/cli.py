"""The ``doorlog`` command line: ``doorlog query FILE.pl`` and friends.

Output follows ProbLog's so that scripts written for ``problog`` keep working;
errors are one line, ``ClassName: message at L:C.``, on stderr with exit 1.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from doorlog.errors import DoorlogError
from doorlog.kc.circuit import COMPILERS, compile  # noqa: F401  (compile registers compilers)
from doorlog.program import Program


def format_probability(value: float) -> str:
    """ProbLog's text format for a probability: 8 significant digits, padded to 10."""
    return f"{value:.8g}".ljust(10)


def format_results(results: dict[str, float]) -> str:
    """ProbLog's text layout: atoms right-aligned and sorted, ``:``, a tab, the value."""
    if not results:
        return "\n"
    width = max(len(name) for name in results)
    lines = [f"{name:>{width}}:\t{format_probability(p)}"
             for name, p in sorted(results.items())]
    return "\n".join(lines) + "\n"


def format_prolog(results: dict[str, float]) -> str:
    """ProbLog's ``--format prolog``: full precision, in query order."""
    return "".join(f"problog_result({name}, {p!r}).\n" for name, p in results.items())


def _query(args: argparse.Namespace) -> int:
    results = Program.from_file(args.file).query(knowledge=args.knowledge)
    if args.format == "json":
        output = json.dumps(dict(sorted(results.items())), indent=1) + "\n"
    elif args.format == "prolog":
        output = format_prolog(results)
    else:
        output = format_results(results)
    sys.stdout.write(output)
    return 0


def _parser() -> argparse.ArgumentParser:
    from doorlog.kc import bdd_compiler  # noqa: F401  (fills COMPILERS)

    parser = argparse.ArgumentParser(
        prog="doorlog", description="Probabilistic logic programming (ProbLog syntax).")
    commands = parser.add_subparsers(dest="command", required=True)
    query = commands.add_parser("query", help="probabilities of a program's queries")
    query.add_argument("file", help="ProbLog program (.pl)")
    query.add_argument("--format", choices=("text", "json", "prolog"), default="text")
    query.add_argument("--knowledge", "-k", choices=sorted(COMPILERS), default="bdd",
                       help="knowledge compiler (default: bdd)")
    query.set_defaults(run=_query)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except DoorlogError as error:
        print(f"{type(error).__name__}: {error}", file=sys.stderr)
        if getattr(error, "caret", None) and error.caret():
            print(error.caret(), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("Interrupted", file=sys.stderr)
        return 130
    except RecursionError:
        print("InternalError: recursion too deep (please report this program)",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
