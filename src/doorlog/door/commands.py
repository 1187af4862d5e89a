"""The door application's part of ``doorlog``: ``predict``, ``experiment``, and
``learn`` from a doors CSV, registered through the command line's hook
(``register``, an entry point of the ``doorlog.applications`` group).

Every fault is a :class:`~doorlog.errors.DoorlogError`, which the CLI prints as
one line on stderr with exit status 1; output files are written atomically,
and their folders are checked before a long run starts.  The door modules are
imported by the commands that use them, so registering costs no numpy.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Protocol

from doorlog.door.experiment_command import add_experiment_command
from doorlog.door.options import noise_option, thresholds_option
from doorlog.errors import DoorlogError
from doorlog.files import check_writable, write_atomically

if TYPE_CHECKING:
    from doorlog.door.features import Thresholds
    from doorlog.door.model import DoorAnswers, DoorModel


class CommandLine(Protocol):
    """What the door commands need of ``doorlog.cli.CommandLine``: the door
    application never imports the engine's command line, which hands itself over
    through the ``doorlog.applications`` hook."""

    def add_command(self, name: str, help: str) -> argparse.ArgumentParser: ...

    def add_learn_format(self, suffix: str, run: Callable[[argparse.Namespace], int],
                         help: str) -> argparse._ArgumentGroup: ...


def register(cli: CommandLine) -> None:
    """Add the door commands to ``doorlog`` (``cli`` is a ``doorlog.cli.CommandLine``)."""
    learn = cli.add_learn_format(".csv", learn_csv_command, "a doors CSV (columns of "
                                 "data/doors.csv), discretised; the model may be a theory "
                                 "name (door, door_paper)")
    learn.add_argument("--thresholds", help="JSON file of discretiser cut points")
    predict = cli.add_command("predict", help="MAP action and action point of doors")
    predict.add_argument("model", help="learnt door model (doorlog learn ... -o FILE), or a "
                         "theory (door, door_paper, or a file with t(_) parameters), learnt "
                         "on the shipped doors and cached")
    predict.add_argument("--door", nargs=4, metavar=("XMIN", "YMIN", "XMAX", "YMAX"))
    predict.add_argument("--handle", nargs=4, metavar=("XMIN", "YMIN", "XMAX", "YMAX"))
    predict.add_argument("--csv", help="doors CSV (columns of data/doors.csv; with labels, "
                         "the accuracy and confusion matrices are reported too)")
    predict.add_argument("--json", action="store_true", help="print JSON")
    predict.add_argument("-o", "--output", help="write the predictions here, not to stdout")
    predict.add_argument("--thresholds", help="JSON file of discretiser cut points "
                         "(default: the ones the model was learnt with)")
    sigma = ("the detector's noise: a standard deviation per box coordinate, as a fraction "
             "of the box's size (0.05) or in pixels (3px), or 4 comma-separated values "
             "(xmin,ymin,xmax,ymax); a CSV's door_sigma / handle_sigma columns override it")
    predict.add_argument("--box-sigma", metavar="SIGMA", help=sigma)
    predict.add_argument("--door-sigma", metavar="SIGMA", help="the door box's noise "
                         "(overrides --box-sigma)")
    predict.add_argument("--handle-sigma", metavar="SIGMA", help="the handle box's noise "
                         "(overrides --box-sigma)")
    predict.add_argument("--explain", action="store_true", help="explain each prediction: "
                         "features, handle kind, weights of evidence between the two most "
                         "probable actions, the rules behind the action point")
    predict.set_defaults(run=predict_command)
    add_experiment_command(cli.add_command("experiment",
                                           help="the paper's evaluation (Tables 2 and 3)"))


def learn_csv_command(args: argparse.Namespace) -> int:
    """``doorlog learn THEORY doors.csv``: discretise, learn, smooth, write; the CSV
    is read in chunks (``--chunk-size``), so memory does not grow with it."""
    from doorlog.door.model import DoorModel
    from doorlog.door.sources import DoorCsvSource
    from doorlog.lfi.sources import CHUNK

    unsupported = [flag for flag, value in (("--workers", args.workers),
                                            ("--scheduler", args.scheduler)) if value]
    if unsupported:
        raise DoorlogError(f"{', '.join(unsupported)}: not for a doors CSV (its distinct doors "
                           "are learnt from in one process)")
    if args.output:
        check_writable(args.output)
    options = {"knowledge": args.knowledge} if args.knowledge else {}
    model = DoorModel(args.model, thresholds=thresholds_option(args), max_iter=args.max_iter,
                      min_improvement=args.min_improvement, seed=args.seed,
                      **options).fit(DoorCsvSource(args.examples, chunk=args.chunk_size or CHUNK))
    summary = model.summary_
    if args.output:
        model.save(args.output)
    if args.json:
        sys.stdout.write(json.dumps({
            "doors": summary.doors, "distinct": summary.distinct,
            "iterations": summary.iterations, "log_likelihood": summary.log_likelihood,
            "repaired": {k: list(v) for k, v in summary.repaired.items()},
            "unsupported": summary.unsupported}, indent=1) + "\n")
        return 0
    if not args.output:
        sys.stdout.write(model.program_text_)
    for door, features in list(summary.repaired.items())[:20]:
        sys.stdout.write(f"door {door} contradicts the theory: learnt with "
                         f"{', '.join(features)} unobserved\n")
    if len(summary.repaired) > 20:
        sys.stdout.write(f"... and {len(summary.repaired) - 20} more doors like these\n")
    if summary.unsupported:
        sys.stdout.write(f"{len(summary.unsupported)} parameters had no training door "
                         "(smoothed to uniform)\n")
    sys.stdout.write(f"log-likelihood: {summary.log_likelihood!r}\n"
                     f"iterations: {summary.iterations}\n")
    return 0


def predict_command(args: argparse.Namespace) -> int:
    from doorlog.door.data import read_table, table_from_rows
    from doorlog.door.rows import CommandLineRows

    if args.csv and (args.door or args.handle):
        raise DoorlogError("give either --csv or --door and --handle, not both")
    if not args.csv and not (args.door and args.handle):
        raise DoorlogError("give the door with --door XMIN YMIN XMAX YMAX and --handle "
                           "XMIN YMIN XMAX YMAX, or many doors with --csv FILE")
    if args.output:
        check_writable(args.output)
    model = load_model(args.model, thresholds_option(args))
    if args.csv and not (args.json or args.explain):
        return _predict_csv(model, args)
    if args.csv:
        table = read_table(args.csv, require_labels=False)
    else:
        row = {f"door_{end}": v for end, v in zip(ENDS, args.door, strict=True)}
        row |= {f"handle_{end}": v for end, v in zip(ENDS, args.handle, strict=True)}
        table = table_from_rows([row], CommandLineRows(), require_labels=False)
    if args.explain:
        explanations = model.explain(table, box_sigma=noise_option(args))
        output = (json.dumps([e.to_dict() for e in explanations] if args.csv
                             else explanations[0].to_dict(), indent=1) + "\n" if args.json
                  else "\n".join(e.text() for e in explanations))
        _write(args.output, output)
        return 0
    answers = model.answer(table, box_sigma=noise_option(args))
    if args.csv:  # --json
        summary = _accuracy(table, answers)
        output = json.dumps({"predictions": [p.to_dict() for p in answers.predictions()]} |
                            (summary.to_dict() if summary else {}), indent=1) + "\n"
    elif args.json:
        output = json.dumps(answers.predictions()[0].to_dict(), indent=1) + "\n"
    else:
        output = _describe(answers.predictions()[0])
    _write(args.output, output)
    return 0


def _predict_csv(model: DoorModel, args: argparse.Namespace) -> int:
    """``predict --csv`` as CSV lines, the doors read and answered a chunk at a
    time, so memory does not grow with the file (``--json`` and ``--explain``
    build one document, in memory); with labels, the accuracy on stderr (on
    stdout with ``-o``)."""
    from doorlog.door.data import read_tables
    from doorlog.lfi.sources import CHUNK

    summary = None

    def lines() -> Iterator[str]:
        nonlocal summary
        yield "id,action,p_action,action_point,p_action_point,unobserved\n"
        for table in read_tables(args.csv, CHUNK, require_labels=False):
            answers = model.answer(table, box_sigma=noise_option(args))
            part = _accuracy(table, answers)
            summary = part if summary is None else summary + part if part else summary
            yield _csv_lines(answers)

    _write(args.output, lines())
    if summary:
        (sys.stdout if args.output else sys.stderr).write(summary.text())
    return 0


ENDS = ("xmin", "ymin", "xmax", "ymax")


def _write(path: str | None, output: str | Iterable[str]) -> None:
    if path:
        write_atomically(path, output)
    else:
        sys.stdout.writelines([output] if isinstance(output, str) else output)


def load_model(name: str, thresholds: Thresholds | None) -> DoorModel:
    """A learnt model file; or a theory (a shipped name, or a file with ``t(...)``
    parameters), learnt on the shipped doors -- once: the learnt model is cached
    (see :func:`doorlog.door.cache.learnt_theory`)."""
    from doorlog.door.cache import learnt_theory
    from doorlog.door.data import shipped_doors
    from doorlog.door.model import DoorModel
    from doorlog.door.theories import TheoryNotFound, is_theory_file, theory_path

    path = pathlib.Path(name)
    if path.is_file() and not is_theory_file(path):
        return DoorModel.from_file(path, thresholds)
    try:
        theory = theory_path(name)
    except TheoryNotFound:
        raise TheoryNotFound(f"no model or theory file {name} (shipped theories: door, "
                             "door_paper)") from None
    return learnt_theory(theory, shipped_doors(), thresholds)


def _csv_lines(answers: DoorAnswers) -> str:
    """One line per door (no header); the part after the id is the same for doors
    with the same features, so it is written once per distinct combination."""
    from doorlog.door.data import ACTION_POINTS, ACTIONS

    d = answers.distinct
    tails = [f"{ACTIONS[a]},{d.action_proba[k, a]:.6f},{ACTION_POINTS[p]},"
             f"{d.point_given_action[k, p]:.6f},{' '.join(d.unobserved[k])}\n"
             for k, (a, p) in enumerate(zip(d.action, d.point, strict=True))]
    return "".join(f"{door_id},{tails[k]}"
                   for door_id, k in zip(answers.ids, answers.rows, strict=True))


def _accuracy(table, answers: DoorAnswers):
    """The accuracy and confusion of the doors that carry labels (None if none do)."""
    from doorlog.door.report import LabelledAccuracy

    return LabelledAccuracy.of(table, answers)


def _describe(prediction) -> str:
    from doorlog.door.data import ACTION_POINTS, ACTIONS

    lines = [f"action: {prediction.action}"]
    lines += [f"  {a:<8}{prediction.action_probabilities[a]:.6f}" for a in ACTIONS]
    lines.append(f"action point (for {prediction.action}): {prediction.action_point}")
    lines += [f"  {p:<8}{prediction.point_probabilities[p]:.6f}" for p in ACTION_POINTS]
    if prediction.unobserved:
        lines.append(f"impossible under the model as measured: answered with "
                     f"{', '.join(prediction.unobserved)} unobserved")
    return "\n".join(lines) + "\n"
