"""The ``doorlog`` command line: ``doorlog query FILE.pl`` and friends.

Output follows ProbLog's so that scripts written for ``problog`` keep working;
errors are one line, ``ClassName: message at L:C.``, on stderr with exit 1.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from contextlib import contextmanager

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, NODE_BUDGET
from doorlog.errors import DoorlogError, TimeLimitError
from doorlog.files import check_writable, write_atomically
from doorlog.grounding.tables import GroundingLimits
from doorlog.kc.circuit import compilers
from doorlog.learn_cli import add_learn, add_lfi
from doorlog.output import format_prolog, format_results
from doorlog.program import Program
from doorlog.tasks.ground import FORMATS
from doorlog.tasks.sample import format_samples


def _query(args: argparse.Namespace) -> int:
    """ProbLog's default task: each file on its own (``Results for FILE:`` when
    there are several), or all of them as one program with ``--combine``."""
    if args.output:
        check_writable(args.output)
    limits = _limits(args)
    groups = [args.files] if args.combine else [[file] for file in args.files]
    if len(groups) == 1:  # errors go to main, which reports them
        output = _results(groups[0], args, limits)
    else:  # as ProbLog: every file is answered, a failed one reported on stderr
        output, status = "", 0
        for files in groups:
            try:
                part = f"Results for {files[0]}:\n" + _results(files, args, limits)
            except DoorlogError as error:
                status = report(error)
                continue
            if not args.output:
                sys.stdout.write(part)
            output += part
        if not args.output:
            return status
    if args.output:
        write_atomically(args.output, output)
    else:
        sys.stdout.write(output)
    return 0 if len(groups) == 1 else status


def _results(files: list[str], args: argparse.Namespace, limits: GroundingLimits) -> str:
    program = load_programs(files, args.arguments)
    portfolio = DEFAULT_PORTFOLIO._replace(budget=args.node_budget or None)
    answers = program.query(knowledge=args.knowledge, limits=limits, portfolio=portfolio)
    if ("query", 1) not in program.db:  # after the evidence is checked: an error is one line
        print(f"Warning: {', '.join(files)} has no query/1: nothing to compute",
              file=sys.stderr)
    return _formatted(answers, args.format)


def _program(args: argparse.Namespace) -> Program:
    """The program a task's command line names (its files and ``-a`` arguments)."""
    return load_programs(args.files, args.arguments)


def load_programs(files: Sequence[str], arguments: Sequence[str] = ()) -> Program:
    """The files (``-``: standard input) as one program, in order; ``arguments``
    are what its ``cmd_args/1`` gives."""
    texts = [(sys.stdin.read(), "<stdin>") if file == "-" else file for file in files]
    if len(texts) == 1 and isinstance(texts[0], str):
        return Program.from_file(texts[0], arguments)
    return Program.from_sources(texts, arguments)


def _formatted(results: dict[str, float], form: str) -> str:
    if form == "json":
        return json.dumps(dict(sorted(results.items())), indent=1) + "\n"
    if form == "prolog":
        return format_prolog(results)
    return format_results(results)


def _mpe(args: argparse.Namespace) -> int:
    """``doorlog mpe FILE``: the most probable world given the evidence, as ``problog mpe``."""
    explanation = _program(args).mpe(knowledge=args.knowledge, limits=_limits(args))
    _emit(args, json.dumps(explanation.to_json(), indent=1) + "\n" if args.format == "json"
          else explanation.to_text())
    return 0


def _map(args: argparse.Namespace) -> int:
    """``doorlog map FILE``: the most probable joint value of the queries given the evidence."""
    found = _program(args).map(knowledge=args.knowledge, limits=_limits(args))
    _emit(args, json.dumps({"queries": found.queries, "probability": found.probability},
                           indent=1) + "\n" if args.format == "json" else found.to_text())
    return 0


def _dt(args: argparse.Namespace) -> int:
    """``doorlog dt FILE``: the decisions of greatest expected utility, as ``problog dt``."""
    found = _program(args).decide(knowledge=args.knowledge, limits=_limits(args))
    _emit(args, json.dumps({"decisions": found.decisions, "utility": found.utility},
                           indent=1) + "\n" if args.format == "json" else found.to_text())
    return 0


def _sample(args: argparse.Namespace) -> int:
    """``doorlog sample FILE -N n``: exact samples of the queries given the evidence."""
    samples = _program(args).sample(args.n, seed=args.seed, knowledge=args.knowledge,
                                    limits=_limits(args))
    if args.format == "json":
        rows = [{"queries": s.queries} | ({"probability": s.probability}
                                          if args.with_probability else {}) for s in samples]
        _emit(args, json.dumps(rows, indent=1) + "\n")
    else:
        _emit(args, format_samples(samples, args.with_probability))
    return 0


def _explain(args: argparse.Namespace) -> int:
    """``doorlog explain FILE``: each query's proofs, most probable first, as ``problog
    explain`` prints them (its transformed program left out), then the probabilities."""
    found = _program(args).explain(limit=args.max_proofs, limits=_limits(args))
    if args.format == "json":
        _emit(args, json.dumps(found.to_json(), indent=1) + "\n")
    else:
        _emit(args, found.proofs_text() + "Probabilities\n-------------\n"
              + format_results(found.probabilities))
    return 0


def _ground(args: argparse.Namespace) -> int:
    """``doorlog ground FILE``: the relevant ground program, as ``problog ground``."""
    _emit(args, _program(args).ground(limits=_limits(args)).formatted(args.format))
    return 0


def _emit(args: argparse.Namespace, text: str) -> None:
    """Write a command's whole output to ``-o`` (atomically) or to stdout."""
    if args.output:
        write_atomically(args.output, text)
    else:
        sys.stdout.write(text)


def _limits(args: argparse.Namespace) -> GroundingLimits:
    return GroundingLimits(**{name: value for name in LIMITS
                              if (value := getattr(args, name)) is not None})


LIMITS = ("max_depth", "max_passes", "max_answers")
"""The grounding limits ``doorlog query`` can raise (see ``GroundingLimits``)."""


APPLICATIONS = "doorlog.applications"
"""Entry-point group of the applications that add to the command line.

Each entry point names a function ``register(cli: CommandLine)``; doorlog's
own door application is one (see pyproject.toml), so this module knows no
application.  Reading entry points (``importlib.metadata``) costs tens of
milliseconds, so the commands no application can change (``query``) are run
without it.
"""

ENGINE_ONLY = ("query", "lfi", "mpe", "map", "dt", "sample", "explain", "ground")
"""Commands that applications cannot extend: run without loading any."""


def positive_int(text: str) -> int:
    """An argparse type: a whole number of at least 1."""
    value = non_negative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, not {value}")
    return value


def positive_float(text: str) -> float:
    """An argparse type: a finite number above 0."""
    value = non_negative_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be above 0, not {text}")
    return value


class _Version(argparse.Action):
    """``--version``, read from the installed package only when asked for (reading
    package metadata costs start-up time every command would pay)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        from importlib.metadata import PackageNotFoundError, version

        try:
            text = version("doorlog")
        except PackageNotFoundError:
            text = "(not installed)"
        print(f"doorlog {text}")
        parser.exit()


def non_negative_int(text: str) -> int:
    """An argparse type: a whole number of at least 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, not {value}")
    return value


def probability(text: str) -> float:
    """An argparse type: a number from 0 to 1."""
    value = non_negative_float(text)
    if value > 1.0:
        raise argparse.ArgumentTypeError(f"must be a probability (0 to 1), not {text}")
    return value


def non_negative_float(text: str) -> float:
    """An argparse type: a finite number of at least 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number of 0 or more, not {text}")
    return value


class CommandLine:
    """What an application may add: subcommands of its own, and example
    formats for ``doorlog learn`` (chosen by the examples file's suffix)."""

    def __init__(self, commands: argparse._SubParsersAction, learn: argparse.ArgumentParser,
                 application: str):
        self._commands, self._learn, self.application = commands, learn, application

    def add_command(self, name: str, help: str) -> argparse.ArgumentParser:
        """A new subcommand; set its ``run`` with ``set_defaults(run=...)``."""
        return self._commands.add_parser(name, help=help)

    def add_learn_format(self, suffix: str, run: Callable[[argparse.Namespace], int],
                         help: str) -> argparse._ArgumentGroup:
        """``doorlog learn MODEL EXAMPLES`` with EXAMPLES ending in ``suffix`` calls
        ``run(args)``; options of this format go into the group returned."""
        self._learn.get_default("learn_formats")[suffix.lower()] = run
        return self._learn.add_argument_group(f"{suffix} examples ({self.application})", help)


def _parser(with_applications: bool = True, only: str | None = None) -> argparse.ArgumentParser:
    """The command line; with ``only``, the options of that subcommand alone.

    Every subcommand is listed (with its help) either way, but a command run
    from the shell parses one subcommand's options, and building the ~110 of
    them all took about a third of a small ``doorlog lfi`` run.
    """
    parser = argparse.ArgumentParser(
        prog="doorlog", description="Probabilistic logic programming (ProbLog syntax).")
    parser.add_argument("--version", action=_Version, nargs=0, help="show the version")
    commands: argparse._SubParsersAction = parser.add_subparsers(dest="command", required=True)
    if only is not None:
        commands = _Only(commands, only)  # type: ignore[assignment]
    query = commands.add_parser("query", help="probabilities of a program's queries "
                                "(also: doorlog FILE.pl)")
    query.add_argument("files", nargs="+", metavar="FILE",
                       help="ProbLog program(s) (.pl); - for standard input")
    query.add_argument("--combine", action="store_true",
                       help="read all the files as one program (as problog --combine)")
    query.add_argument("--format", choices=("text", "json", "prolog"), default="text")
    _add_common(query)
    query.add_argument("--node-budget", type=non_negative_int, metavar="N",
                       default=NODE_BUDGET,
                       help=f"circuit nodes each compiler may build before the other is "
                       f"tried (default {NODE_BUDGET:,}; 0: no limit)")
    query.set_defaults(run=_query)
    _task(commands, "mpe", _mpe, "the most probable world given the evidence")
    _task(commands, "map", _map, "the most probable joint value of the queries given the "
          "evidence (the rest summed out)")
    _task(commands, "dt", _dt, "the ?::d decisions of greatest expected utility")
    explain = _task(commands, "explain", _explain, "each query's proofs with their "
                    "probabilities, most probable first", knowledge=False)
    explain.add_argument("--max-proofs", type=positive_int, metavar="N",
                         help="at most N proofs per query (default: all)")
    _task(commands, "ground", _ground, "the relevant ground program", knowledge=False,
          formats=FORMATS)
    sample = _task(commands, "sample", _sample, "exact samples of the queries given the "
                   "evidence")
    sample.add_argument("-N", "-n", dest="n", type=non_negative_int, default=1,
                        help="number of samples (default 1)")
    sample.add_argument("--seed", "-s", type=int, help="random seed (repeatable samples)")
    sample.add_argument("--with-probability", action="store_true",
                        help="show each sample's probability (of its choices)")
    types = {"non_negative_int": non_negative_int, "non_negative_float": non_negative_float,
             "positive_int": positive_int,
             "probability": probability}
    learn = add_learn(commands, types)
    add_lfi(commands, types)
    if with_applications:
        _add_applications(commands, learn)
    return parser


class _Only:
    """Subcommands of which only one gets its options: the others get a parser that
    drops whatever the builders add (they are listed, never parsed)."""

    def __init__(self, commands: argparse._SubParsersAction, name: str):
        self._commands, self._name = commands, name

    def add_parser(self, name: str, **options) -> argparse.ArgumentParser | _Dropped:
        parser = self._commands.add_parser(name, **options)
        return parser if name == self._name else _Dropped()


class _Dropped:
    """A subcommand's parser that is never used: every call is dropped."""

    def __getattr__(self, name: str):
        return lambda *args, **options: self


def _task(commands: argparse._SubParsersAction, name: str, run, help: str,
          knowledge: bool = True, formats: Sequence[str] = ("text", "json")
          ) -> argparse.ArgumentParser:
    """A task's subcommand: its files, ``--format`` and the options shared with query."""
    command = commands.add_parser(name, help=help)
    command.add_argument("files", nargs="+", metavar="FILE",
                         help="ProbLog program(s); - for stdin")
    command.add_argument("--format", choices=formats, default=formats[0])
    _add_common(command, knowledge)
    command.set_defaults(run=run)
    return command


def _add_common(command: argparse.ArgumentParser, knowledge: bool = True) -> None:
    """The options every inference command shares with ``doorlog query``."""
    if knowledge:
        command.add_argument("--knowledge", "-k", choices=compilers(), default="bdd",
                             help="knowledge compiler (default: bdd)")
    command.add_argument("-o", "--output", help="write the results here instead of stdout")
    command.add_argument("-a", "--arg", action="append", default=[], dest="arguments",
                         metavar="ARG", help="an argument for the program's cmd_args/1 "
                         "(repeat for more; as problog -a)")
    command.add_argument("--timeout", type=positive_float, metavar="SECONDS",
                         help="stop with TimeoutError after this long (as problog --timeout)")
    for name in LIMITS:
        command.add_argument(f"--{name.replace('_', '-')}", type=positive_int, metavar="N",
                             help=f"grounding limit (default "
                             f"{getattr(GroundingLimits(), name):,})")


def _add_applications(commands: argparse._SubParsersAction,
                      learn: argparse.ArgumentParser) -> None:
    from importlib.metadata import entry_points

    for entry in entry_points(group=APPLICATIONS):
        try:
            register = entry.load()
        except (ImportError, AttributeError) as error:
            print(f"doorlog: application {entry.name} ({entry.value}) cannot be loaded: "
                  f"{error}", file=sys.stderr)
            continue
        register(CommandLine(commands, learn, entry.name))


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if a == "-" or not a.startswith("-")), None)
    if command is not None and (command == "-" or command.endswith(".pl")):
        argv.insert(0, "query")  # doorlog FILE.pl, as problog FILE.pl
        command = "query"
    engine = command in ENGINE_ONLY
    args = _parse(_parser(with_applications=not engine, only=command if engine else None),
                  argv)
    timeout = getattr(args, "timeout", None)
    try:
        with _time_limit(timeout):
            return args.run(args)
    except DoorlogError as error:
        return report(error)
    except KeyboardInterrupt:
        print("Interrupted", file=sys.stderr)
        return 130
    except RecursionError:
        print("InternalError: recursion too deep (please report this program)",
              file=sys.stderr)
        return 2
    except Exception as error:  # a bug of doorlog's: one line, not a traceback
        print(f"InternalError: {type(error).__name__}: {error} (please report this program)",
              file=sys.stderr)
        return 2


def report(error: DoorlogError) -> int:
    """Print an error as ProbLog does, ``ClassName: message at L:C.`` (and a caret): 1."""
    print(f"{type(error).__name__}: {error}", file=sys.stderr)
    if getattr(error, "caret", None) and error.caret():
        print(error.caret(), file=sys.stderr)
    return 1


def _parse(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    """Parse ``argv``; an unknown option is answered with its subcommand's usage."""
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        commands = next(a for a in parser._actions
                        if isinstance(a, argparse._SubParsersAction))
        commands.choices[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    return args


@contextmanager
def _time_limit(seconds: float | None):
    """Raise ``TimeLimitError`` in whatever runs if it takes longer than ``seconds``."""
    if not seconds:
        yield
        return
    import signal

    def expire(signum: int, frame: object) -> None:
        raise TimeLimitError(f"Timeout exceeded ({seconds:g} s)")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


if __name__ == "__main__":
    sys.exit(main())
