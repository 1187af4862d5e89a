"""``doorlog experiment``: the paper's evaluation from the command line.

The default is the paper's protocol (five random 30/30 splits of the shipped
doors, seed 0); ``--repeats R`` draws R random splits, ``--folds K`` runs
K-fold cross-validation instead, ``--train-size N`` sets the training doors
per random split (default: half the doors, so any data set works).  Output
paths are checked before the run; progress goes to stderr (``--quiet``: none).
"""

from __future__ import annotations

import argparse
import json
import sys

from doorlog.door.options import thresholds_option
from doorlog.files import check_writable, write_atomically
from doorlog.progress import Progress


def add_experiment_command(experiment: argparse.ArgumentParser) -> None:
    experiment.add_argument("--data",
                            help="doors CSV (default: the 60 doors shipped with doorlog)")
    design = experiment.add_mutually_exclusive_group()
    design.add_argument("--repeats", "--splits", type=int, default=5, metavar="R",
                        help="random train/test splits (default 5, the paper's)")
    design.add_argument("--folds", type=int, metavar="K",
                        help="K-fold cross-validation instead of random splits")
    experiment.add_argument("--train-size", type=int, metavar="N",
                            help="training doors per random split (default: half the doors; "
                            "the rest are tested)")
    experiment.add_argument("--seed", type=int, default=0)
    experiment.add_argument("--json", metavar="OUT", help="write the results as JSON here "
                            "(with every test door's prediction and probabilities)")
    experiment.add_argument("--plot", metavar="OUT.png", help="bar charts and confusion "
                            "matrices, as .png, .svg or .pdf (needs matplotlib)")
    experiment.add_argument("--confusion", action="store_true",
                            help="also print the confusion matrices")
    experiment.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    experiment.add_argument("--thresholds", help="JSON file of discretiser cut points")
    experiment.add_argument("--noise", metavar="SIGMAS", type=_sigmas,
                            help="instead of the paper's tables, perturb the test boxes by "
                            "Gaussian noise of each sigma (comma-separated fractions of the "
                            "box size, e.g. 0,0.02,0.05,0.1,0.2) and compare J48 and door.pl "
                            "on hard features with door.pl told the noise; --json and --plot "
                            "then hold this study")
    experiment.set_defaults(run=experiment_command)


def experiment_command(args: argparse.Namespace) -> int:
    from doorlog.door.data import load_doors, shipped_doors
    from doorlog.door.experiment import METHODS, run_experiment
    from doorlog.door.plotting import check_plot_path
    from doorlog.door.report import format_report, write_plot
    from doorlog.door.splits import ExperimentError, fold_splits, random_splits

    if args.json:
        check_writable(args.json)
    if args.plot:
        check_plot_path(args.plot)
    if args.folds is not None and args.train_size is not None:
        raise ExperimentError("--train-size is for random splits; K-fold cross-validation "
                              "trains on the other K - 1 folds")
    thresholds = thresholds_option(args)
    doors = load_doors(args.data or shipped_doors())
    splits = (fold_splits(doors, args.folds, args.seed) if args.folds is not None else
              random_splits(doors, args.repeats, args.train_size, args.seed))
    progress = Progress("experiment", total=len(METHODS) * len(splits), unit="fit",
                        quiet=args.quiet)
    done = 0

    def advance(method: str, split: int) -> None:
        nonlocal done
        done += 1
        progress.update(done, f"{method}, split {split}/{len(splits)}")

    if args.noise is not None:
        return _noise_command(args, doors, splits, thresholds)
    result = run_experiment(doors, splits, seed=args.seed, thresholds=thresholds,
                            progress=advance)
    progress.close()
    sys.stdout.write(format_report(result, confusion=args.confusion))
    if args.json:
        write_atomically(args.json, json.dumps(result.to_dict(), indent=1) + "\n")
    if args.plot:
        write_plot(result, args.plot)
    return 0


def _sigmas(text: str) -> list[float]:
    """``--noise``: comma-separated sigmas, each a fraction of the box size, under the
    one rule ``BoxSigma.parse`` applies to every sigma (a finite number >= 0)."""
    from doorlog.door.noise import BadSigma, BoxSigma

    values = []
    for part in text.split(","):
        try:
            sigma = BoxSigma.parse(part, "sigma")
        except BadSigma as error:
            raise argparse.ArgumentTypeError(error.base_message) from None
        if sigma.pixels:
            raise argparse.ArgumentTypeError(f"sigma: a fraction of the box size, not "
                                             f"pixels, got {part.strip()!r}")
        values.append(sigma.values[0])
    return values


def _noise_command(args: argparse.Namespace, doors, splits, thresholds) -> int:
    from doorlog.door.noise_experiment import (
        format_noise_report,
        run_noise_experiment,
        write_noise_plot,
    )

    progress = Progress("noise", total=len(splits), unit="split", quiet=args.quiet)
    done = 0

    def advance(sigma: str, split: int) -> None:
        nonlocal done
        if sigma == f"sigma {args.noise[-1]:g}":
            done += 1
            progress.update(done, f"split {split}/{len(splits)}")

    result = run_noise_experiment(doors, splits, args.noise, seed=args.seed,
                                  thresholds=thresholds, progress=advance)
    progress.close()
    sys.stdout.write(format_noise_report(result))
    if args.json:
        write_atomically(args.json, json.dumps(result.to_dict(), indent=1) + "\n")
    if args.plot:
        write_noise_plot(result, args.plot)
    return 0
