"""A doors CSV read in chunks: the same doors, the same errors, the same learning."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from doorlog.cli import main
from doorlog.door.counting import evidence, label_codes
from doorlog.door.data import ACTION_POINTS, ACTIONS, read_table, read_tables
from doorlog.door.features import feature_codes
from doorlog.door.model import theory_path
from doorlog.door.sources import DoorCsvSource
from doorlog.errors import DoorlogError
from doorlog.lfi import learn
from doorlog.program import Program

DATA = ROOT / "data" / "doors.csv"


def test_tables_in_chunks_are_the_whole_table_in_pieces():
    whole = read_table(DATA)
    pieces = list(read_tables(DATA, 17))
    assert [len(t) for t in pieces[:-1]] == [17] * (len(pieces) - 1)
    assert [i for t in pieces for i in t.ids] == whole.ids
    assert np.array_equal(np.vstack([t.boxes for t in pieces]), whole.boxes)
    assert pieces[-1].names.where(len(pieces[-1]) - 1) == whole.names.where(len(whole) - 1)


def test_a_bad_row_in_a_later_chunk_is_named_as_in_the_whole_file(tmp_path):
    lines = DATA.read_text().splitlines()
    lines[30] = lines[30].replace(",knob,", ",knob,extra,") + ",x"
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(DoorlogError) as whole:
        read_table(bad)
    with pytest.raises(DoorlogError) as chunked:
        list(read_tables(bad, 7))
    assert str(chunked.value) == str(whole.value) and "row 31" in str(whole.value)


def test_learning_from_a_door_csv_source_is_learning_from_every_door():
    table = read_table(DATA)
    codes = np.column_stack([feature_codes(table.boxes), label_codes(table.actions, ACTIONS),
                             label_codes(table.points, ACTION_POINTS)])
    program = Program.from_file(theory_path("door"))
    every = [{atom: bool(v) for atom, v in evidence(row).items()} for row in codes]
    expected = learn(program, every, max_iter=15)
    result = learn(Program.from_file(theory_path("door")), DoorCsvSource(DATA, chunk=23),
                   max_iter=15)
    assert result.iterations == expected.iterations
    assert result.weights == pytest.approx(expected.weights, abs=1e-12, rel=0)


def test_cluster_flags_are_refused_for_a_doors_csv(capsys):
    assert main(["learn", "door", str(DATA), "--workers", "2", "-q"]) == 1
    assert "--workers: not for a doors CSV" in capsys.readouterr().err


def _fitted(theory, X, **options):
    from doorlog.door.model import DoorModel

    model = DoorModel(theory, max_iter=40, **options).fit(X)
    return model.weights_, model.summary_, model.program_text_


@pytest.mark.parametrize("theory", ["door", "door_paper"])
def test_fitting_a_door_csv_in_chunks_is_fitting_the_whole_table(theory):
    streamed = _fitted(theory, DoorCsvSource(DATA, chunk=7))
    whole = _fitted(theory, read_table(DATA))
    assert streamed[0] == pytest.approx(whole[0], abs=1e-12, rel=0)
    assert streamed[1:] == whole[1:]
    if theory == "door_paper":  # its hard rules make EM repair doors: named as in memory
        assert len(streamed[1].repaired) > 5


def test_a_streamed_fit_reads_the_doors_in_chunks_only(monkeypatch):
    import doorlog.door.training as training

    def whole_table(*_args, **_kwargs):
        raise AssertionError("read the whole file")

    monkeypatch.setattr(training, "read_table", whole_table)
    weights, summary, _ = _fitted("door", DoorCsvSource(DATA, chunk=9))
    assert summary.doors == 60 and summary.distinct == 45 and weights


def test_a_noisy_door_in_a_streamed_csv_gets_the_noise_aware_fit(tmp_path):
    lines = DATA.read_text(encoding="utf-8").splitlines()
    noisy = [lines[0] + ",handle_sigma"] + [f"{line},{'2px' if i == 40 else ''}"
                                             for i, line in enumerate(lines[1:])]
    path = tmp_path / "noisy.csv"
    path.write_text("\n".join(noisy) + "\n", encoding="utf-8")
    streamed = _fitted("door", DoorCsvSource(path, chunk=8))
    whole = _fitted("door", read_table(path))
    assert streamed[0] == pytest.approx(whole[0], abs=1e-12, rel=0)
    assert streamed[1:] == whole[1:]
    assert streamed[0] != pytest.approx(_fitted("door", read_table(DATA))[0], abs=1e-9)


def test_learn_on_a_doors_csv_gives_one_model_whatever_the_chunk_size(tmp_path, capsys):
    outputs = []
    for chunk in ("5", "100000"):
        out = tmp_path / f"model-{chunk}.pl"
        assert main(["learn", "door", str(DATA), "--chunk-size", chunk, "-o", str(out),
                     "-n", "30"]) == 0
        outputs.append(out.read_text(encoding="utf-8"))
    assert outputs[0] == outputs[1] and "from 60 doors" in outputs[0]


def test_a_bad_row_in_a_late_chunk_fails_learn_before_any_output(tmp_path, capsys):
    lines = DATA.read_text(encoding="utf-8").splitlines()
    lines[50] = ",".join(["yank" if cell in ACTIONS else cell for cell in lines[50].split(",")])
    bad, out = tmp_path / "bad.csv", tmp_path / "model.pl"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert main(["learn", "door", str(bad), "--chunk-size", "7", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "row 51" in err and "yank" in err and err.count("\n") == 1
    assert not out.exists()


def test_an_empty_doors_csv_has_nothing_to_learn(tmp_path, capsys):
    empty = tmp_path / "empty.csv"
    empty.write_text(DATA.read_text(encoding="utf-8").splitlines()[0] + "\n", encoding="utf-8")
    assert main(["learn", "door", str(empty)]) == 1
    assert "No training doors" in capsys.readouterr().err


def _predict_csv(tmp_path, capsys, data, *extra):
    out = tmp_path / "predictions.csv"
    status = main(["predict", "door", "--csv", str(data), "-o", str(out), *extra])
    return status, (out.read_text(encoding="utf-8") if out.exists() else None), \
        capsys.readouterr()


def test_predict_csv_in_chunks_writes_what_the_whole_file_gives(tmp_path, capsys, monkeypatch):
    import doorlog.lfi.sources

    whole = _predict_csv(tmp_path, capsys, DATA)
    monkeypatch.setattr(doorlog.lfi.sources, "CHUNK", 7)
    chunked = _predict_csv(tmp_path, capsys, DATA)
    assert whole[0] == chunked[0] == 0
    assert whole[1] == chunked[1] and whole[1].count("\n") == 61
    assert whole[2].out == chunked[2].out and "action accuracy:" in whole[2].out


def test_a_bad_row_in_a_late_chunk_leaves_no_predictions_file(tmp_path, capsys, monkeypatch):
    import doorlog.lfi.sources

    lines = DATA.read_text(encoding="utf-8").splitlines()
    cells = lines[50].split(",")
    lines[50] = ",".join(cells[:4] + ["wide"] + cells[5:])  # door_xmin
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    monkeypatch.setattr(doorlog.lfi.sources, "CHUNK", 7)
    status, written, streams = _predict_csv(tmp_path, capsys, bad)
    assert status == 1 and written is None
    assert "row 51" in streams.err and streams.err.count("\n") == 1
