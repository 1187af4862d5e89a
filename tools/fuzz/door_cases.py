"""Door inputs: box values and flags of ``doorlog predict``, doors CSVs for
``predict --csv`` and ``learn door CSV``, thresholds files, damaged models,
and ``experiment`` flags.

Each case starts from good input (the shipped ``data/doors.csv``, a model
learnt from it once per run) and damages a few cells, values or flags.
Where the damage makes the input plainly wrong (a NaN or infinite
coordinate, an empty box, a duplicate id, ``--max-iter -1``) the case expects
doorlog to refuse it.
"""

from __future__ import annotations

import base64
import csv
import io
import json
import math
import random
import subprocess
import sys
import tempfile
from pathlib import Path

from tools.fuzz.cases import Case
from tools.fuzz.mutate import mutate
from tools.fuzz.runner import ROOT, child_env

DATA = ROOT / "data" / "doors.csv"
BOX_COLUMNS = ["door_xmin", "door_ymin", "door_xmax", "door_ymax",
               "handle_xmin", "handle_ymin", "handle_xmax", "handle_ymax"]
ODD_VALUES = ["0", "-1", "1e-300", "1e300", "1e999", "nan", "NaN", "inf", "-inf", "-0",
              "1" + "0" * 400, "1e-320", "abc", "", "0x10", "1_000", "٣", " 5 ", "5.", ".5",
              "+5", "1e", "--1", "4.9e-324", "１２"]
ODD_CELLS = ODD_VALUES + ["sideways", "Turn", "turnc ", '"a, b"', "\x00", "λ", "knob\nx", "'"]
DEFAULT_THRESHOLDS = {"aspect_ratio": [0.5, 0.8, 1.25, 2.0], "rel_width": [0.12, 0.3],
                      "rel_height": [0.1, 0.3], "x_pos": [1 / 3, 2 / 3],
                      "y_pos": [1 / 3, 2 / 3]}


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def box_fault(values: list[str]) -> str:
    """Why these eight coordinates are plainly wrong ("" if they may be fine)."""
    numbers = [_number(v) for v in values]
    if any(n is None for n in numbers):
        return ""          # argparse refuses it (usage error) or it is not a number
    if any(not math.isfinite(n) for n in numbers):
        return "a coordinate is not finite"
    for box in (numbers[:4], numbers[4:]):
        if box[0] >= box[2] or box[1] >= box[3]:
            return "an empty box (min >= max)"
    return ""


def csv_fault(text: str) -> str:
    """Why a doors CSV is plainly wrong, as Python's csv module reads it ("" if it may
    be fine): a box column missing, a row longer than the header, a box cell that is
    absent or not a finite number, a duplicate id."""
    try:
        table = list(csv.reader(io.StringIO(text)))
    except csv.Error:       # a NUL byte, say: what doorlog makes of it is its business
        return ""
    if not table:
        return ""
    header, rows = table[0], [r for r in table[1:] if r]
    if rows and any(c not in header for c in BOX_COLUMNS):
        return "a box column is missing"
    ids = [r[0] for r in rows]
    if len(set(ids)) < len(ids):
        return "a duplicate id"
    for number, row in enumerate(rows, 2):
        if len(row) > len(header):
            return f"row {number} has more cells than the header"
        for column in BOX_COLUMNS:
            index = header.index(column)
            value = _number(row[index]) if index < len(row) else None
            if value is None or not math.isfinite(value):
                return f"row {number}, column {column}: not a finite number"
    return ""


class DoorCases:
    """Makes door cases; learns the model they predict with once, on first use."""

    def __init__(self) -> None:
        self.csv_lines = DATA.read_text(encoding="utf-8").splitlines()
        self.model: str | None = None

    def learnt_model(self) -> str:
        if self.model is None:
            with tempfile.TemporaryDirectory() as folder:
                subprocess.run([sys.executable, "-m", "doorlog.cli", "learn", "door", str(DATA),
                                "-o", "model.pl"], cwd=folder, env=child_env(), check=True,
                               capture_output=True, timeout=300)
                self.model = Path(folder, "model.pl").read_text(encoding="utf-8")
        return self.model

    def __call__(self, rng: random.Random, process: bool) -> Case:
        maker = rng.choice([self.predict_box] * 4 + [self.predict_csv] * 2 + [self.learn_csv] * 2
                           + [self.thresholds, self.damaged_model, self.experiment])
        case = maker(rng)
        case.process = process
        return case

    # --- the cases ----------------------------------------------------------------

    def _cli(self, kind: str, argv: list[str], files: dict, fuzzed: str | None = None,
             expect_error: str = "") -> Case:
        return Case(kind, {"kind": "cli", "argv": argv, "files": files}, fuzzed, expect_error)

    def predict_box(self, rng: random.Random) -> Case:
        row = rng.choice(self.csv_lines[1:]).split(",")
        header = self.csv_lines[0].split(",")
        values = [row[header.index(c)] for c in BOX_COLUMNS]
        for _ in range(rng.randint(1, 3)):
            i = rng.randrange(8)
            r = rng.random()
            if r < 0.5:
                values[i] = rng.choice(ODD_VALUES)
            elif r < 0.7:                     # swap a min and its max
                j = i ^ 2
                values[i], values[j] = values[j], values[i]
            elif r < 0.85:                    # a box of (near) zero size
                j = i ^ 2 if i % 4 < 2 else i
                values[j] = rng.choice([values[i ^ 2 if j == i else i],
                                        f"{values[i]}.{'0' * 300}1"])
            else:                             # a whole box scaled to tiny, huge or negative
                factor = rng.choice([1e-300, 1e-310, 1e300, -1.0])
                box = slice(0, 4) if i < 4 else slice(4, 8)
                values[box] = [repr((_number(v) or 0.0) * factor) for v in values[box]]
        argv = ["predict", "model.pl", "--door", *values[:4], "--handle", *values[4:]]
        files = {"model.pl": {"text": self.learnt_model()}}
        argv = self._flags(rng, argv, files)
        return self._cli("door-predict", argv, files, expect_error=box_fault(values))

    def _flags(self, rng: random.Random, argv: list[str], files: dict) -> list[str]:
        if rng.random() < 0.3:
            argv.append("--json")
        if rng.random() < 0.15:
            files["t.json"] = {"text": json.dumps(DEFAULT_THRESHOLDS)}
            argv += ["--thresholds", "t.json"]
        if rng.random() < 0.1:
            argv.insert(rng.randrange(1, len(argv) + 1), rng.choice(
                ["--csv", "--door", "--handle", "--frobnicate", "-k", "--json", "--", "-"]))
        return argv

    def _damaged_csv(self, rng: random.Random) -> tuple[str, str]:
        """A doors CSV with a few faults, and why it is plainly wrong ("" if it may pass)."""
        header = self.csv_lines[0].split(",")
        rows = [r.split(",") for r in rng.sample(self.csv_lines[1:], rng.randint(1, 12))]
        for _ in range(rng.randint(0, 3)):
            if not rows:
                break
            r = rng.random()
            row = rng.choice(rows)
            if r < 0.4:
                row[rng.randrange(len(row))] = rng.choice(ODD_CELLS)
            elif r < 0.5:
                del row[rng.randrange(len(row))]
            elif r < 0.6:
                row.append(rng.choice(ODD_CELLS))
            elif r < 0.7:
                rows.append(list(row))
            elif r < 0.8:
                col = rng.randrange(len(header))
                header = header[:col] + header[col + 1:]
                rows = [x[:col] + x[col + 1:] for x in rows]
            elif r < 0.9:
                rows = [list(x) for _ in range(rng.choice([10, 100])) for x in rows]
                for k, x in enumerate(rows):
                    x[0] = f"r{k}"
            else:
                rows = []
        text = "\n".join(",".join(x) for x in [header, *rows]) + "\n"
        r = rng.random()
        if r < 0.05:
            return "\ufeff" + text, ""
        if r < 0.1:
            text = text.replace("\n", "\r\n")
        elif r < 0.15:
            text = text[: rng.randrange(len(text) + 1)]
        elif r < 0.18:
            text = text.replace(",", ";")
        return text, csv_fault(text)

    def predict_csv(self, rng: random.Random) -> Case:
        text, fault = self._damaged_csv(rng)
        files = {"model.pl": {"text": self.learnt_model()}, "doors.csv": {"text": text}}
        argv = self._flags(rng, ["predict", "model.pl", "--csv", "doors.csv"], files)
        return self._cli("door-predict-csv", argv, files, "doors.csv", fault)

    def learn_csv(self, rng: random.Random) -> Case:
        text, fault = self._damaged_csv(rng)
        if rng.random() < 0.05:
            files = {"doors.csv": {"b64": base64.b64encode(rng.randbytes(200)).decode()}}
        else:
            files = {"doors.csv": {"text": text}}
        theory = rng.choice(["door", "door", "door_paper", "nodoor", "model.pl"])
        if theory == "model.pl":
            files["model.pl"] = {"text": mutate(rng, self.learnt_model())}
        argv = ["learn", theory, "doors.csv"]
        argv, flag_fault = learn_flags(rng, argv)
        return self._cli("door-learn", argv, files, "doors.csv",
                         fault or flag_fault or ("unknown theory" if theory == "nodoor" else ""))

    def thresholds(self, rng: random.Random) -> Case:
        data = json.loads(json.dumps(DEFAULT_THRESHOLDS))
        key = rng.choice(sorted(data))
        r = rng.random()
        fault = "bad thresholds"
        if r < 0.15:
            data[key][0] = rng.choice([float("nan"), float("inf"), -1.0, "a", None, True, 1e999])
        elif r < 0.3:
            data[key].reverse()
        elif r < 0.4:
            data[key].append(5.0)
        elif r < 0.5:
            data["zoom"] = [1]
        elif r < 0.6:
            data = [data]
        elif r < 0.7:
            data[key] = {"a": 1}
        elif r < 0.8:
            data = {k: v for k, v in data.items() if k != key}
            fault = ""
        else:
            fault = ""
        text = json.dumps(data)
        if rng.random() < 0.15:
            text = text[: rng.randrange(len(text))]
            fault = "bad thresholds"
        files = {"model.pl": {"text": self.learnt_model()}, "t.json": {"text": text}}
        if rng.random() < 0.5:
            argv = ["predict", "model.pl", "--door", "161", "223", "486", "902", "--handle",
                    "173", "572", "195", "609", "--thresholds", "t.json"]
        else:
            files["doors.csv"] = {"text": "\n".join(self.csv_lines[:15]) + "\n"}
            argv = ["learn", "door", "doors.csv", "--thresholds", "t.json", "--max-iter", "3"]
        return self._cli("door-thresholds", argv, files, "t.json", fault)

    def damaged_model(self, rng: random.Random) -> Case:
        files = {"model.pl": {"text": mutate(rng, self.learnt_model())}}
        argv = ["predict", "model.pl", "--door", "161", "223", "486", "902", "--handle", "173",
                "572", "195", "609"]
        return self._cli("door-model", argv, files, "model.pl")

    def experiment(self, rng: random.Random) -> Case:
        # Splits cost about 0.2 s each on 14 doors: 100 of them (seed S11, door cases 203
        # and 297) took 19 s, a run of the budget's twice, not a hang.
        files = {"doors.csv": {"text": "\n".join(self.csv_lines[: rng.randint(1, 14)]) + "\n"}}
        splits = rng.choice(["-1", "0", "1", "2", "3", "12", "x", "99999999999999999999"])
        argv = ["experiment", "--data", "doors.csv", "--splits", splits,
                "--seed", rng.choice(["0", "-1", str(2**70)])]
        fault = "splits below 1" if splits.lstrip("-").isdigit() and int(splits) < 1 else ""
        return self._cli("door-experiment", argv, files, "doors.csv", fault)


def learn_flags(rng: random.Random, argv: list[str]) -> tuple[list[str], str]:
    """``doorlog learn`` options, now and then odd ones, and why they are plainly wrong."""
    odd = rng.random() < 0.3
    fault = ""
    iters = rng.choice(["0", "-1", "x", "1"] if odd else ["3", "5", "20"])
    argv += ["--max-iter", iters]
    if iters == "-1":
        fault = "--max-iter -1"
    if rng.random() < 0.4:
        value = rng.choice(["nan", "-1", "inf", "1e999", "-inf"] if odd else ["0", "1e-10",
                                                                              "1e-3"])
        argv += ["--min-improvement", value]
        if value == "nan":
            fault = fault or "--min-improvement nan"
    if rng.random() < 0.3:
        argv += ["--seed", rng.choice(["-5", str(2**70), "1.5"] if odd else ["0", "7"])]
    if rng.random() < 0.3:
        argv += ["-k", rng.choice(["bdd", "ddnnf", "sdd"] if odd else ["bdd", "ddnnf"])]
    if rng.random() < 0.3:
        argv.append("--json")
    if rng.random() < 0.3:
        argv.append("--skip-inconsistent")
    if rng.random() < 0.4:
        argv += ["-o", rng.choice(["missing/out.pl", ".", "model.pl"] if odd else ["out.pl"])]
    return argv, fault
