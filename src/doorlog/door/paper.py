"""The paper's published figures (Tables 2 and 3), copied with their source.

They are facts to print beside ours, not targets: the paper's 60 images were
never published, and ``data/doors.csv`` is a different set of 60 real doors
(see ``data/README.md``).  The protocol they come from, as the paper states it:
five random splits into 30 training and 30 test images; ProbLog LFI on the
training half, MAP inference on the test half (the action, then the action
point for the predicted action); "Avg. success" is the mean number of correct
test doors per split, "Percentage" that mean over 30.  The random classifier
draws from the training half's class priors; the relational row used the
paper's hard background rules, our ``door_paper.pl``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

SOURCE = ("B. Moldovan, L. Antanas, M. Hoffmann: Opening Doors: An Initial SRL Approach "
          "(KU Leuven), Tables 2 and 3")

TEST_DOORS_PER_SPLIT = 30
SPLITS = 5


@dataclass(frozen=True)
class PaperFigure:
    """One row of the paper's tables."""

    avg_success: float
    """Mean correct test doors per split (of 30)."""
    percent: float


PAPER_FIGURES: Mapping[str, Mapping[str, PaperFigure]] = MappingProxyType({
    "action": MappingProxyType({
        "random": PaperFigure(8.6, 28.67),
        "majority": PaperFigure(9.2, 30.67),
        "j48": PaperFigure(21.4, 71.33),
        "relational": PaperFigure(23.6, 78.67),
    }),
    "action_point": MappingProxyType({
        "random": PaperFigure(16.0, 53.33),
        "majority": PaperFigure(21.2, 70.67),
        "j48": PaperFigure(22.6, 75.33),
        "relational": PaperFigure(23.0, 76.67),
    }),
})
"""By task and the paper's method (Weka's J48; "relational" is ProbLog's LFI)."""

PAPER_METHOD: Mapping[str, str] = MappingProxyType({
    "random": "random", "majority": "majority", "j48": "j48", "door_paper": "relational",
    "door": "relational"})
"""Our method -> the paper's row it is shown beside (both theories beside its one)."""


def paper_figure(task: str, method: str) -> PaperFigure | None:
    """The paper's figure to show beside our ``method`` on ``task``, if it has one."""
    row = PAPER_METHOD.get(method)
    return PAPER_FIGURES[task].get(row) if row else None


def to_dict() -> dict[str, object]:
    return {"source": SOURCE, "splits": SPLITS, "test_doors_per_split": TEST_DOORS_PER_SPLIT,
            "figures": {task: {m: {"avg_success": f.avg_success, "percent": f.percent}
                               for m, f in rows.items()} for task, rows in PAPER_FIGURES.items()},
            "shown_beside": dict(PAPER_METHOD)}
