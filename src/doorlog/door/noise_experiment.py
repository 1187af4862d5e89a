"""What uncertain detections cost, and what soft evidence buys
(``doorlog experiment --noise 0,0.02,0.05,0.1,0.2``).

On the same splits as the paper's evaluation, each method learns from the
clean training boxes; the test boxes are then perturbed by Gaussian noise of
each sigma (a fraction of each box's size, per coordinate,
:func:`~doorlog.door.noise.perturb`), with one seeded draw per split and
sigma that every method sees, and each method predicts from the noisy boxes:

- ``j48``: the C4.5 tree on the hard-discretised noisy features;
- ``hard``: the relational model (``door.pl``) on the same hard features;
- ``soft``: the same learnt model, told the noise (``box_sigma`` = sigma):
  the noisy boxes as virtual evidence (:mod:`doorlog.door.soft`).

Per sigma and method: accuracy of both tasks (the action point for the
predicted action, as in the paper), with the spread across splits and the
95 % interval of :mod:`doorlog.door.statistics`; the log-loss and Brier score
of P(action) and of P(action point) (marginal over the action), over all
test doors; and the paired test of ``soft`` against ``hard`` on the action.
Log-loss clips probabilities at ``EPSILON``, as scikit-learn does, so a tree
leaf's 0 costs 34.5 nats rather than infinity.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from doorlog.door.data import CLASSES, TASKS, Door, DoorTable
from doorlog.door.experiment import tree_answers
from doorlog.door.features import Thresholds
from doorlog.door.model import DoorModel
from doorlog.door.noise import perturb
from doorlog.door.splits import Split
from doorlog.door.statistics import Interval, PairedTest, paired_test, split_interval
from doorlog.door.theories import TheoryCache

NOISE_METHODS: Mapping[str, str] = MappingProxyType({
    "j48": "J48, hard features",
    "hard": "door.pl, hard features",
    "soft": "door.pl, box_sigma = sigma",
})
EPSILON = 1e-15

__all__ = ["NOISE_METHODS", "NoiseResult", "format_noise_report", "run_noise_experiment",
           "write_noise_plot"]


@dataclass
class NoiseCell:
    """One method at one sigma: per split and test door, right or wrong, and the
    probabilities it gave the true classes (all test doors of all splits)."""

    correct: dict[str, list[np.ndarray]] = field(
        default_factory=lambda: {task: [] for task in TASKS})
    probabilities: dict[str, list[np.ndarray]] = field(
        default_factory=lambda: {task: [] for task in TASKS})
    truth: dict[str, list[np.ndarray]] = field(
        default_factory=lambda: {task: [] for task in TASKS})

    def add(self, task: str, truth: Sequence[str], predicted: Sequence[str],
            probabilities: np.ndarray) -> None:
        codes = np.array([CLASSES[task].index(t) for t in truth])
        self.correct[task].append(np.array([t == p for t, p in zip(truth, predicted,
                                                                     strict=True)], float))
        self.probabilities[task].append(np.asarray(probabilities, dtype=float))
        self.truth[task].append(codes)

    def accuracy(self, task: str, test: float, train: float) -> Interval:
        return split_interval([100 * c.mean() for c in self.correct[task]], test, train)

    def log_loss(self, task: str) -> float:
        p = np.concatenate(self.probabilities[task])
        truth = np.concatenate(self.truth[task])
        return float(-np.mean(np.log(np.clip(p[np.arange(len(truth)), truth], EPSILON, 1))))

    def brier(self, task: str) -> float:
        """Multi-class Brier score: the mean squared distance to the one-hot truth."""
        p = np.concatenate(self.probabilities[task])
        truth = np.concatenate(self.truth[task])
        return float(np.mean(np.sum((p - np.eye(p.shape[1])[truth]) ** 2, axis=1)))


@dataclass
class NoiseResult:
    sigmas: list[float]
    splits: list[Split]
    seed: int
    cells: dict[tuple[float, str], NoiseCell]

    def sizes(self) -> tuple[float, float]:
        return (float(np.mean([len(s.test) for s in self.splits])),
                float(np.mean([len(s.train) for s in self.splits])))

    def soft_against_hard(self, sigma: float) -> PairedTest:
        soft, hard = self.cells[(sigma, "soft")], self.cells[(sigma, "hard")]
        scores = {f"{k}:{i}": int(a - b) for k, (s, h) in enumerate(zip(
            soft.correct["action"], hard.correct["action"], strict=True))
            for i, (a, b) in enumerate(zip(s, h, strict=True))}
        difference = float(np.mean([100 * (s.mean() - h.mean()) for s, h in zip(
            soft.correct["action"], hard.correct["action"], strict=True)]))
        return paired_test(scores, difference, self.seed)

    def rows(self) -> list[dict[str, object]]:
        test, train = self.sizes()
        rows = []
        for sigma in self.sigmas:
            for method in NOISE_METHODS:
                cell = self.cells[(sigma, method)]
                row: dict[str, object] = {"sigma": sigma, "method": method}
                for task in TASKS:
                    row[f"{task}_accuracy"] = cell.accuracy(task, test, train).to_dict()
                    row[f"{task}_log_loss"] = cell.log_loss(task)
                    row[f"{task}_brier"] = cell.brier(task)
                rows.append(row)
        return rows

    def to_dict(self) -> dict[str, object]:
        return {"seed": self.seed, "sigmas": self.sigmas, "methods": dict(NOISE_METHODS),
                "log_loss_clip": EPSILON, "rows": self.rows(),
                "soft_against_hard_action": {str(s): self.soft_against_hard(s).to_dict()
                                             for s in self.sigmas}}


def run_noise_experiment(doors: Sequence[Door], splits: Sequence[Split], sigmas: Sequence[float],
                         *, seed: int = 0, thresholds: Thresholds | None = None,
                         progress: Callable[[str, int], None] | None = None) -> NoiseResult:
    """See the module docstring; ``progress(sigma, split)`` after each split."""
    thresholds = thresholds or Thresholds()
    by_id = {door.id: door for door in doors}
    cells = {(s, m): NoiseCell() for s in sigmas for m in NOISE_METHODS}
    theories = TheoryCache()
    for split in splits:
        train = [by_id[i] for i in split.train]
        test = DoorTable.from_doors([by_id[i] for i in split.test])
        model = DoorModel("door", thresholds=thresholds, seed=seed, theories=theories).fit(
            DoorTable.from_doors(train))
        for k, sigma in enumerate(sigmas):
            noisy = _with_boxes(test, perturb(test.boxes, sigma, seed * 7919 + 1000 * split.number
                                              + k))
            truths = {"action": test.actions, "action_point": test.points}
            tree = tree_answers(train, noisy.doors(), thresholds)
            for task in TASKS:
                cells[(sigma, "j48")].add(task, truths[task], tree[task][0], tree[task][1])
            for method, box_sigma in (("hard", 0), ("soft", sigma)):
                answers = model.answer(noisy, box_sigma=box_sigma)
                labels = answers.labels()
                cells[(sigma, method)].add("action", truths["action"], labels[:, 0],
                                           answers.action_proba)
                cells[(sigma, method)].add("action_point", truths["action_point"],
                                           labels[:, 1], answers.point_marginal)
            if progress is not None:
                progress(f"sigma {sigma:g}", split.number)
    return NoiseResult(list(sigmas), list(splits), seed, cells)


def _with_boxes(table: DoorTable, boxes: np.ndarray) -> DoorTable:
    return DoorTable(table.ids, boxes, table.actions, table.points, table.names)


def format_noise_report(result: NoiseResult) -> str:
    """The noise table: per sigma and method, accuracy (mean over splits, 95 %
    interval) of both tasks, and log-loss / Brier of both tasks."""
    from doorlog.door.report import grid

    header = ["sigma", "method", "action %", "95% CI", "point %", "action log-loss",
              "action Brier", "point log-loss", "point Brier"]
    lines = []
    for row in result.rows():
        action, point = row["action_accuracy"], row["action_point_accuracy"]
        ci = ("n/a" if action["ci_low"] is None
              else f"{action['ci_low']:.1f}-{action['ci_high']:.1f}")
        lines.append([f"{row['sigma']:g}", NOISE_METHODS[row["method"]],
                      f"{action['mean']:.2f}", ci, f"{point['mean']:.2f}",
                      f"{row['action_log_loss']:.3f}", f"{row['action_brier']:.3f}",
                      f"{row['action_point_log_loss']:.3f}", f"{row['action_point_brier']:.3f}"])
    tests = [f"  sigma {s:g}: soft - hard = {t.difference:+.2f} points, "
             f"{t.doors_differing} doors differ, p = {t.p_value:.3g}"
             for s in result.sigmas for t in [result.soft_against_hard(s)]]
    return ("Noisy test boxes (door.pl; sigma = noise per coordinate as a fraction of the "
            f"box's size; {len(result.splits)} splits, seed {result.seed})\n"
            + grid(header, lines) + "\nPaired test, soft against hard evidence (action):\n"
            + "\n".join(tests) + "\n")


def write_noise_plot(result: NoiseResult, path: str | pathlib.Path) -> None:
    """Accuracy (both tasks) and action log-loss against sigma, one line per method."""
    from doorlog.door.plotting import file_pyplot, save_figure

    pyplot = file_pyplot(path)
    rows = result.rows()
    figure, axes = pyplot.subplots(1, 3, figsize=(13, 3.8))
    for method, label in NOISE_METHODS.items():
        mine = [r for r in rows if r["method"] == method]
        for axis, key in zip(axes[:2], ("action_accuracy", "action_point_accuracy"),
                             strict=True):
            axis.plot(result.sigmas, [r[key]["mean"] for r in mine], marker="o", label=label)
        axes[2].plot(result.sigmas, [r["action_log_loss"] for r in mine], marker="o",
                     label=label)
    for axis, title in zip(axes, ("action accuracy (%)", "action-point accuracy (%)",
                                  "action log-loss (nats)"), strict=True):
        axis.set_title(title)
        axis.set_xlabel("sigma (fraction of box size)")
    axes[2].set_yscale("log")
    axes[0].legend()
    figure.tight_layout()
    save_figure(figure, path)
