"""Printing an experiment: the paper's Tables 2 and 3, confusion matrices, plots.

Tables follow the paper's layout -- Method, Total experiments, Avg. success
(mean correct test doors per split), Percentage -- then what a reader needs to
judge a difference of a few points: the standard deviation across splits and
the 95 % interval (:mod:`doorlog.door.statistics`), the paper's published
figure (:mod:`doorlog.door.paper`), and for each relational model the p-value
of the paired test against J48 and against the majority class.
"""

from __future__ import annotations

import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from doorlog.door import paper
from doorlog.door.answers import DoorAnswers
from doorlog.door.data import ACTION_POINTS, ACTIONS, DoorTable
from doorlog.door.experiment import (
    BASELINES,
    PLAIN_NAIVE_BAYES,
    PLAIN_NETWORK,
    TASKS,
    ExperimentResult,
    MethodResult,
)
from doorlog.door.plotting import file_pyplot, save_figure
from doorlog.door.statistics import PAIRED_TEST

TITLES = MappingProxyType({"action": "Table 2. Action recognition",
                          "action_point": "Table 3. Action-point recognition"})

BASELINE_NAMES = MappingProxyType({"j48": "J48", "majority": "majority"})


def format_table(result: ExperimentResult, task: str) -> str:
    """One of the paper's two tables, with the spread, the paper and the p-values."""
    header = ("Method", "Total experiments", "Avg. success", "Percentage", "Std",
              "95 % CI", "Paper", *(f"p vs {BASELINE_NAMES[b]}" for b in BASELINES))
    rows = []
    for method in result.methods:
        scores = method.task(task)
        spread = result.interval(method, task)
        figure = paper.paper_figure(task, method.name)
        tests = [result.comparison(method.name, b, task) for b in BASELINES]
        rows.append((method.label, str(scores.tested), f"{scores.average:.2f}",
                     f"{scores.percentage:.1f} %",
                     "n/a" if spread.std is None else f"{spread.std:.1f}",
                     "n/a" if spread.low is None else
                     f"{spread.low:.1f}-{spread.high:.1f} %",
                     "" if figure is None else f"{figure.percent:.2f} % ({figure.avg_success:g})",
                     *("" if t is None else _p(t.p_value) for t in tests)))
    caption = f"{TITLES[task]} ({result.design}, seed {result.seed})"
    return caption + "\n" + grid(header, rows)


def _p(value: float) -> str:
    return "< 0.001" if value < 0.001 else f"{value:.3f}"


def format_notes(result: ExperimentResult) -> str:
    """What the extra columns mean, and each comparison's difference."""
    lines = ["Std: standard deviation of the per-split percentages.  95 % CI: corrected "
             "resampled t interval (Nadeau",
             "and Bengio; the splits share doors, so the textbook interval is too narrow), "
             "clipped to 0-100 %.",
             "Paper: the published percentage (avg. success) of Moldovan, Antanas and Hoffmann's "
             "Tables 2 and 3,",
             "on other doors than ours; its relational row is shown beside both theories.",
             f"p: {PAIRED_TEST}, two-sided:"]
    for c in result.comparisons():
        p = _p(c.test.p_value)
        lines.append(f"  {c.method} vs {BASELINE_NAMES[c.baseline]}, "
                     f"{c.task.replace('_', ' ')}: {c.test.difference:+.1f} points, "
                     f"{c.test.doors_differing} doors differ, p {p if p[0] == '<' else '= ' + p}")
    return "\n".join(lines) + "\n"


def grid(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A text table: the first column left-aligned, the others right-aligned."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                         for i, (c, w) in enumerate(zip(cells, widths, strict=True))).rstrip()

    return "\n".join([line(header), line(["-" * w for w in widths]),
                      *map(line, rows)]) + "\n"


def confusion_grid(title: str, classes: Sequence[str], matrix: np.ndarray) -> str:
    """True class by row, predicted by column; decimals for expected counts."""
    fractional = not np.allclose(matrix, np.round(matrix))
    cell = (lambda v: f"{v:.1f}") if fractional else (lambda v: f"{int(round(v))}")
    rows = [(label, *(cell(v) for v in matrix[i])) for i, label in enumerate(classes)]
    return f"{title}:\n" + grid(("true \\ predicted", *classes), rows)


def format_confusion(method: MethodResult, task: str) -> str:
    """Confusion matrix summed over the splits (expected counts for the random
    classifier, hence the decimals)."""
    scores = method.task(task)
    return confusion_grid(f"{method.label}, {task.replace('_', ' ')}", scores.classes,
                          scores.confusion)


def format_parameters(result: ExperimentResult) -> str:
    """Free parameters of each theory, and how many its rules remove."""
    header = ("Model", "Action model", "Point model", "Total")
    nb, bn = PLAIN_NAIVE_BAYES.action, PLAIN_NETWORK
    rows = [("plain Naive Bayes (action)", str(nb), "", ""),
            ("plain Bayesian network", str(bn.action), str(bn.point), str(bn.total))]
    for method in result.methods:
        p = method.parameters
        if p is None:
            continue
        rows.append((method.label, f"{p.action} ({p.action - nb:+d})",
                     f"{p.point} ({p.point - bn.point:+d})",
                     f"{p.total} ({p.total - bn.total:+d})"))
    return ("Free parameters (in brackets: change from the plain Naive Bayes / "
            "Bayesian network)\n" + grid(header, rows))


def format_remedies(result: ExperimentResult) -> str:
    """How often each relational model needed its impossible-door remedies."""
    header = ("Model", "Training doors repaired", "Test doors rescued by smoothing",
              "Test doors with features unobserved", "EM iterations")
    rows = []
    for method in result.methods:
        r = method.remedies
        if r is not None:
            iterations = r.em_iterations
            shown = (", ".join(map(str, iterations)) if len(iterations) <= 10 else
                     f"{min(iterations)}-{max(iterations)}, median {np.median(iterations):g}")
            rows.append((method.label, str(r.training_repaired),
                         str(r.test_rescued_by_smoothing), str(r.test_unobserved), shown))
    return ("Impossible doors (summed over splits; see doorlog.door.remedies)\n"
            + grid(header, rows))


def format_report(result: ExperimentResult, confusion: bool = False) -> str:
    """Everything ``doorlog experiment`` prints (the matrices with ``confusion``)."""
    parts = [format_table(result, task) for task in TASKS]
    parts.append(format_notes(result))
    if any(m.parameters for m in result.methods):
        parts += [format_parameters(result), format_remedies(result)]
    if confusion:
        parts.append("Confusion matrices (summed over splits)")
        for task in TASKS:
            parts += [format_confusion(m, task) for m in result.methods]
    timing = ", ".join(f"{m.name} {m.seconds:.1f} s" for m in result.methods)
    parts.append(f"Time: {result.seconds:.1f} s ({timing})\n")
    return "\n".join(parts)


@dataclass(frozen=True)
class LabelledAccuracy:
    """``doorlog predict --csv`` on doors with labels: each task's accuracy and
    confusion over the doors that carry that label."""

    correct: dict[str, int]
    labelled: dict[str, int]
    confusion: dict[str, np.ndarray]

    @classmethod
    def of(cls, table: DoorTable, answers: DoorAnswers) -> LabelledAccuracy | None:
        truth = {"action": table.actions, "action_point": table.points}
        predicted = {"action": answers.action, "action_point": answers.point}
        classes = {"action": ACTIONS, "action_point": ACTION_POINTS}
        correct, labelled, confusion = {}, {}, {}
        for task in TASKS:
            index = {c: i for i, c in enumerate(classes[task])} | {None: -1}
            true = np.fromiter(map(index.__getitem__, truth[task]), dtype=int,
                               count=len(truth[task]))
            known = true >= 0
            matrix = np.zeros((len(classes[task]),) * 2, dtype=int)
            np.add.at(matrix, (true[known], predicted[task][known]), 1)
            confusion[task] = matrix
            correct[task], labelled[task] = int(np.trace(matrix)), int(matrix.sum())
        if not any(labelled.values()):
            return None
        return cls(correct, labelled, confusion)

    def __add__(self, other: LabelledAccuracy) -> LabelledAccuracy:
        """The accuracy over both sets of doors (``predict --csv`` adds chunks)."""
        return LabelledAccuracy({t: self.correct[t] + other.correct[t] for t in TASKS},
                                {t: self.labelled[t] + other.labelled[t] for t in TASKS},
                                {t: self.confusion[t] + other.confusion[t] for t in TASKS})

    def to_dict(self) -> dict[str, object]:
        return {"accuracy": {t: self.correct[t] / self.labelled[t] if self.labelled[t] else None
                             for t in TASKS},
                "labelled": self.labelled,
                "confusion": {t: m.tolist() for t, m in self.confusion.items()}}

    def text(self) -> str:
        classes = {"action": ACTIONS, "action_point": ACTION_POINTS}
        lines = []
        for task in TASKS:
            n = self.labelled[task]
            if n:
                lines.append(f"{task.replace('_', ' ')} accuracy: "
                             f"{100 * self.correct[task] / n:.1f} % ({self.correct[task]}/{n} "
                             "labelled doors)")
        parts = ["\n".join(lines) + "\n"]
        parts += [confusion_grid(f"confusion, {task.replace('_', ' ')}", classes[task],
                                 self.confusion[task]) for task in TASKS if self.labelled[task]]
        return "\n".join(parts)


# --- plots ---------------------------------------------------------------------------

def write_plot(result: ExperimentResult, path: str | pathlib.Path) -> None:
    """The two tables as bar charts (95 % intervals as error bars, the paper's
    figures as markers) and every confusion matrix, in the format of the
    file's extension, written atomically."""
    pyplot = file_pyplot(path)
    methods = result.methods
    columns = max(2, len(methods))
    figure = pyplot.figure(figsize=(3.6 * columns, 11))
    layout = figure.add_gridspec(3, 2 * columns)
    for k, task in enumerate(TASKS):
        _bars(figure.add_subplot(layout[0, k * columns:(k + 1) * columns]), result, task)
    for row, task in enumerate(TASKS, start=1):
        for column, method in enumerate(methods):
            start = column * 2 * columns // len(methods)
            stop = (column + 1) * 2 * columns // len(methods)
            _matrix(figure.add_subplot(layout[row, start:stop]), method, task)
    figure.tight_layout()
    save_figure(figure, path)


def _bars(axis, result: ExperimentResult, task: str) -> None:
    methods = result.methods
    values = [m.task(task).percentage for m in methods]
    intervals = [result.interval(m, task) for m in methods]
    low = [v - (i.low if i.low is not None else v)
           for v, i in zip(values, intervals, strict=True)]
    high = [(i.high if i.high is not None else v) - v
            for v, i in zip(values, intervals, strict=True)]
    axis.bar(range(len(methods)), values, color="tab:blue", yerr=[low, high], capsize=4,
             label="ours (bars: 95 % CI across splits)")
    figures = [paper.paper_figure(task, m.name) for m in methods]
    shown = [(x, f.percent) for x, f in enumerate(figures) if f is not None]
    if shown:
        axis.scatter(*zip(*shown, strict=True), marker="D", color="black", zorder=3,
                     label="paper")
    axis.set_xticks(range(len(methods)), [m.name for m in methods], rotation=30)
    axis.set_ylim(0, 100)
    axis.set_ylabel("correct test doors (%)")
    axis.set_title(TITLES[task])
    axis.legend(loc="upper left", fontsize=7)
    for x, value in enumerate(values):
        axis.text(x + 0.1, value + 1, f"{value:.1f}", ha="left", fontsize=8)


def _matrix(axis, method: MethodResult, task: str) -> None:
    scores = method.task(task)
    matrix = scores.confusion
    fractional = not np.allclose(matrix, np.round(matrix))
    axis.imshow(matrix, cmap="Blues")
    ticks = range(len(scores.classes))
    axis.set_xticks(ticks, scores.classes, rotation=60, fontsize=7)
    axis.set_yticks(ticks, scores.classes, fontsize=7)
    axis.set_xlabel("predicted")
    axis.set_ylabel("true")
    axis.set_title(f"{method.name}: {task.replace('_', ' ')}", fontsize=9)
    for (i, j), value in np.ndenumerate(matrix):
        if value:
            axis.text(j, i, f"{value:.1f}" if fractional else f"{value:.0f}", ha="center",
                      va="center", fontsize=6 if fractional else 7)
