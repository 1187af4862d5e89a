"""Example sources read in chunks: the same learning as from examples held in memory."""

from __future__ import annotations

import itertools
import json
import sys

import pytest

from doorlog import DoorlogError, Program
from doorlog.cli import main
from doorlog.errors import InvalidFileError
from doorlog.lfi import learn
from doorlog.lfi.sources import ColumnSource, EvidenceSource, distinct_examples

MODEL = """\
t(0.3)::burglary. t(0.4)::earthquake.
t(0.8)::alarm :- burglary.
t(0.6)::alarm :- earthquake.
"""
ATOMS = ["burglary", "earthquake", "alarm"]


def rows() -> list[dict[str, bool]]:
    """Partial interpretations, with repeats: every pattern of true/false/unobserved
    over the three atoms but the impossible one (an alarm without a cause), the
    ones with alarm observed three times."""
    found = []
    for values in itertools.product([True, False, None], repeat=3):
        row = {a: v for a, v in zip(ATOMS, values, strict=True) if v is not None}
        if row and values != (False, False, True):
            found += [row] * (3 if "alarm" in row else 1)
    return found


def evidence_text(examples: list[dict[str, bool]]) -> str:
    return "---\n".join("".join(f"evidence({a}, {str(v).lower()}).\n" for a, v in row.items())
                        for row in examples)


def csv_text(examples: list[dict[str, bool]]) -> str:
    lines = [",".join(ATOMS)] + [",".join("" if row.get(a) is None else str(row[a]).lower()
                                          for a in ATOMS) for row in examples]
    return "\n".join(lines) + "\n"


def assert_same(result, expected):
    assert result.iterations == expected.iterations
    assert result.weights == pytest.approx(expected.weights, abs=1e-12, rel=0)
    assert result.log_likelihood == pytest.approx(expected.log_likelihood, abs=1e-9, rel=0)


@pytest.fixture
def in_memory():
    return learn(Program.from_string(MODEL), rows(), max_iter=30)


def test_evidence_chunks_hold_distinct_examples_weighted_by_count(tmp_path):
    path = tmp_path / "ex.ev"
    path.write_text(evidence_text(rows()))
    chunks = list(EvidenceSource(path, chunk=4).chunks())
    assert sum(e.weight for chunk in chunks for e in chunk) == len(rows())
    for chunk in chunks:
        assert sum(e.weight for e in chunk) <= 4
        assert len({e.observations for e in chunk}) == len(chunk)
    merged = distinct_examples(EvidenceSource(path, chunk=4))
    assert len(merged) == 25 and sorted({e.weight for e in merged}) == [1.0, 3.0]


@pytest.mark.parametrize("chunk", [1, 5, 1000])
def test_learning_from_an_evidence_source_is_learning_in_memory(tmp_path, in_memory, chunk):
    path = tmp_path / "ex.ev"
    path.write_text(evidence_text(rows()))
    assert_same(learn(Program.from_string(MODEL), EvidenceSource(path, chunk)), in_memory)


@pytest.mark.parametrize("chunk", [3, 1000])
def test_learning_from_a_column_csv_is_learning_in_memory(tmp_path, in_memory, chunk):
    path = tmp_path / "ex.csv"
    path.write_text(csv_text(rows()))
    assert_same(learn(Program.from_string(MODEL), ColumnSource(path, chunk)), in_memory)


@pytest.mark.parametrize("chunk", [1, 4, 1000])
def test_a_tables_distinct_rows_come_in_the_order_they_first_occur(tmp_path, chunk):
    path = tmp_path / "ex.csv"
    path.write_text(csv_text(rows()))
    expected: dict[tuple, list] = {}  # by hand: the first line of each row, and its count
    for line, row in enumerate(rows(), start=2):
        expected.setdefault(tuple(row.items()), [f"{path}:{line}", 0])[1] += 1
    got = [(tuple((str(a), v) for a, v in e.observations), e.name, e.weight)
           for e in ColumnSource(path, chunk).distinct()]
    assert got == [(row, name, count) for row, (name, count) in expected.items()]
    assert distinct_examples(ColumnSource(path, chunk)) == ColumnSource(path, chunk).distinct()


def test_learning_from_parquet_is_learning_in_memory(tmp_path, in_memory):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    examples = rows()
    table = pa.table({a: [row.get(a) for row in examples] for a in ATOMS})
    pq.write_table(table, tmp_path / "bool.parquet", row_group_size=7)
    text = pa.table({a: [None if row.get(a) is None else str(row[a]).lower()
                         for row in examples] for a in ATOMS})
    pq.write_table(text, tmp_path / "text.parquet")
    for name in ("bool.parquet", "text.parquet"):
        source = ColumnSource(tmp_path / name, chunk=5)
        assert_same(learn(Program.from_string(MODEL), source), in_memory)


def test_a_malformed_csv_value_names_file_and_line(tmp_path):
    path = tmp_path / "ex.csv"
    path.write_text("burglary,alarm\ntrue,false\nfalse,yes\n")
    with pytest.raises(InvalidFileError, match=r"ex.csv:3: value 'yes' \(column 2\)"):
        distinct_examples(ColumnSource(path))
    path.write_text("burglary,alarm\ntrue,false\nfalse\n")
    with pytest.raises(InvalidFileError, match=r"ex.csv:3: 1 values for 2 columns"):
        distinct_examples(ColumnSource(path))
    path.write_text("burglary,alarm(X)\ntrue,false\n")
    with pytest.raises(InvalidFileError, match="not a ground atom"):
        distinct_examples(ColumnSource(path))


def test_a_malformed_parquet_value_names_file_and_row(tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    pq.write_table(pa.table({"alarm": ["true"] * 5 + ["maybe"]}), tmp_path / "ex.parquet")
    with pytest.raises(InvalidFileError, match=r"ex.parquet: row 6: value 'maybe'"):
        distinct_examples(ColumnSource(tmp_path / "ex.parquet", chunk=4))


def test_a_malformed_evidence_block_names_file_and_line(tmp_path):
    path = tmp_path / "ex.ev"
    path.write_text(evidence_text(rows()[:3]) + "---\nevidence(alarm, maybe).\n")
    with pytest.raises(DoorlogError, match=r"not maybe at 13:1 in .*ex.ev"):
        distinct_examples(EvidenceSource(path, chunk=2))


def test_cli_learns_from_columns_in_chunks_and_writes_nothing_on_a_bad_row(tmp_path, capsys):
    model, good, bad = tmp_path / "m.pl", tmp_path / "good.csv", tmp_path / "bad.csv"
    model.write_text(MODEL)
    good.write_text(csv_text(rows()))
    bad.write_text(csv_text(rows()) + "true,false,perhaps\n")
    out = tmp_path / "learnt.pl"
    assert main(["learn", str(model), str(good), "--columns", "--chunk-size", "4",
                 "-n", "30", "-o", str(out), "-q", "--json"]) == 0
    expected = learn(Program.from_string(MODEL), rows(), max_iter=30)
    summary = json.loads(capsys.readouterr().out)
    assert summary["weights"] == pytest.approx(expected.weights, abs=1e-12, rel=0)
    assert out.read_text().count("::") == 4
    out.unlink()
    assert main(["learn", str(model), str(bad), "--columns", "-o", str(out), "-q"]) != 0
    assert "bad.csv:61: value 'perhaps'" in capsys.readouterr().err
    assert not out.exists()


def test_cluster_flags_name_the_extra_when_dask_is_missing(tmp_path, capsys, monkeypatch):
    (tmp_path / "m.pl").write_text(MODEL)
    (tmp_path / "ex.ev").write_text(evidence_text(rows()))
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # its import fails
    out = tmp_path / "out.pl"
    for flag in (["--workers", "2"], ["--scheduler", "tcp://127.0.0.1:1"]):
        assert main(["learn", str(tmp_path / "m.pl"), str(tmp_path / "ex.ev"), *flag,
                     "-o", str(out)]) == 1
        assert "pip install 'doorlog[distributed]'" in capsys.readouterr().err
        assert not out.exists()
