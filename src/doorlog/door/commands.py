"""The door subcommands of ``doorlog``: ``predict``, ``experiment``, and
``learn`` from a doors CSV.

Every fault is a :class:`~doorlog.errors.DoorlogError`, which the CLI prints as
one line on stderr with exit status 1; output files are written atomically.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
from typing import TYPE_CHECKING

from doorlog.errors import DoorlogError
from doorlog.files import write_atomically

if TYPE_CHECKING:
    from doorlog.door.features import Thresholds

# The door modules are imported by the commands that use them, so that
# ``doorlog query``, which registers these commands too, does not load them.


def default_data() -> pathlib.Path:
    """The 60 doors shipped inside the package (``data/doors.csv`` of the checkout
    links to them), so an installed doorlog runs its experiment from any folder."""
    from importlib import resources

    return pathlib.Path(str(resources.files("doorlog") / "data" / "doors.csv"))


def add_door_commands(commands: argparse._SubParsersAction,
                      learn: argparse.ArgumentParser) -> None:
    """Register ``predict`` and ``experiment``; give ``learn`` ``--thresholds``."""
    learn.add_argument("--thresholds", help="JSON file of discretiser cut points "
                       "(for a .csv examples file)")
    predict = commands.add_parser("predict", help="MAP action and action point of doors")
    predict.add_argument("model", help="learnt door model (doorlog learn ... -o FILE)")
    predict.add_argument("--door", nargs=4, type=float, metavar=("XMIN", "YMIN", "XMAX", "YMAX"))
    predict.add_argument("--handle", nargs=4, type=float,
                         metavar=("XMIN", "YMIN", "XMAX", "YMAX"))
    predict.add_argument("--csv", help="doors CSV (columns of data/doors.csv; labels optional)")
    predict.add_argument("--json", action="store_true", help="print JSON")
    predict.add_argument("--thresholds", help="JSON file of discretiser cut points "
                         "(default: the ones the model was learnt with)")
    predict.set_defaults(run=predict_command)
    experiment = commands.add_parser("experiment",
                                     help="the paper's evaluation (Tables 2 and 3)")
    experiment.add_argument("--data",
                            help="doors CSV (default: the 60 doors shipped with doorlog)")
    experiment.add_argument("--splits", type=int, default=5)
    experiment.add_argument("--seed", type=int, default=0)
    experiment.add_argument("--json", metavar="OUT", help="write the results as JSON here")
    experiment.add_argument("--plot", metavar="OUT.png", help="bar charts and confusion "
                            "matrices (needs matplotlib)")
    experiment.add_argument("--thresholds", help="JSON file of discretiser cut points")
    experiment.set_defaults(run=experiment_command)


def _thresholds(args: argparse.Namespace) -> Thresholds | None:
    from doorlog.door.features import Thresholds

    return Thresholds.from_file(args.thresholds) if getattr(args, "thresholds", None) else None


def learn_csv_command(args: argparse.Namespace) -> int:
    """``doorlog learn THEORY doors.csv``: discretise, learn, smooth, write."""
    from doorlog.door.data import load_doors
    from doorlog.door.model import DoorModel

    doors = load_doors(args.examples)
    model = DoorModel(args.model, thresholds=_thresholds(args), max_iter=args.max_iter,
                      min_improvement=args.min_improvement, seed=args.seed,
                      knowledge=args.knowledge).fit(doors)
    summary = model.summary
    if args.output:
        model.save(args.output)
    if args.json:
        sys.stdout.write(json.dumps({
            "doors": summary.doors, "iterations": summary.iterations,
            "log_likelihood": summary.log_likelihood,
            "repaired": {k: list(v) for k, v in summary.repaired.items()},
            "unsupported": summary.unsupported}, indent=1) + "\n")
        return 0
    if not args.output:
        sys.stdout.write(model.program_text)
    for door, features in summary.repaired.items():
        sys.stdout.write(f"door {door} contradicts the theory: learnt with "
                         f"{', '.join(features)} unobserved\n")
    if summary.unsupported:
        sys.stdout.write(f"{len(summary.unsupported)} parameters had no training door "
                         "(smoothed to uniform)\n")
    sys.stdout.write(f"log-likelihood: {summary.log_likelihood!r}\n"
                     f"iterations: {summary.iterations}\n")
    return 0


def predict_command(args: argparse.Namespace) -> int:
    from doorlog.door.data import doors_from_rows, load_doors
    from doorlog.door.model import DoorModel

    if args.csv and (args.door or args.handle):
        raise DoorlogError("give either --csv or --door and --handle, not both")
    if args.csv:
        doors = load_doors(args.csv, require_labels=False)
    elif args.door and args.handle:
        names = ("xmin", "ymin", "xmax", "ymax")
        row = {"id": "door"} | {f"door_{n}": v for n, v in zip(names, args.door, strict=True)}
        row |= {f"handle_{n}": v for n, v in zip(names, args.handle, strict=True)}
        doors = doors_from_rows([row], source="--door/--handle", require_labels=False)
    else:
        raise DoorlogError("give the door with --door XMIN YMIN XMAX YMAX and --handle "
                           "XMIN YMIN XMAX YMAX, or many doors with --csv FILE")
    predictions = DoorModel.from_file(args.model, _thresholds(args)).predict_doors(doors)
    if args.json:
        data = [p.to_dict() for p in predictions]
        sys.stdout.write(json.dumps(data if args.csv else data[0], indent=1) + "\n")
    elif args.csv:
        sys.stdout.write("id,action,p_action,action_point,p_action_point,unobserved\n")
        for p in predictions:
            sys.stdout.write(f"{p.door_id},{p.action},{p.action_probabilities[p.action]:.6f},"
                             f"{p.action_point},{p.point_probabilities[p.action_point]:.6f},"
                             f"{' '.join(p.unobserved)}\n")
    else:
        sys.stdout.write(_describe(predictions[0]))
    return 0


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


def experiment_command(args: argparse.Namespace) -> int:
    from doorlog.door.data import load_doors
    from doorlog.door.experiment import run_experiment
    from doorlog.door.report import format_report, write_plot

    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise DoorlogError("--plot needs matplotlib: pip install 'doorlog[plot]'") \
                from None
    doors = load_doors(args.data or default_data())
    result = run_experiment(doors, splits=args.splits, seed=args.seed,
                            thresholds=_thresholds(args), progress=_progress(args.splits))
    sys.stdout.write(format_report(result))
    if args.json:
        write_atomically(args.json, json.dumps(result.to_dict(), indent=1) + "\n")
    if args.plot:
        write_plot(result, args.plot)
    return 0


def _progress(splits: int):
    """A tqdm bar on a terminal when tqdm is installed (the ``progress`` extra)."""
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    bar = tqdm(total=splits * 5, desc="experiment", unit="split", file=sys.stderr)

    def advance(method: str, split: int) -> None:
        bar.set_postfix(method=method)
        bar.update(1)

    return advance
