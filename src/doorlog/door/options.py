"""Command-line options of the door commands (``--thresholds`` for ``predict``,
``learn`` and ``experiment``; the sigmas for ``predict``), in a module below
the commands, so that none of them imports another for an option.  The door modules
they need are imported when an option is read, so registering the commands
costs no numpy."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from doorlog.door.features import Thresholds
    from doorlog.door.noise import NoiseModel

__all__ = ["noise_option", "thresholds_option"]


def noise_option(args: argparse.Namespace) -> NoiseModel | None:
    """The noise the command line gives (None: the model's own)."""
    from doorlog.door.noise import BOXES, NoiseModel

    given = {box: getattr(args, f"{box}_sigma") or args.box_sigma for box in BOXES}
    if not any(given.values()):
        return None
    return NoiseModel(*(NoiseModel.parse(given[box] or 0, f"--{box}-sigma").door
                        for box in BOXES))


def thresholds_option(args: argparse.Namespace) -> Thresholds | None:
    from doorlog.door.features import Thresholds

    return Thresholds.from_file(args.thresholds) if getattr(args, "thresholds", None) else None
