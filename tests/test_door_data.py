"""Loading and checking door rows: the shipped data set and one test per bad-row kind."""

from __future__ import annotations

import pathlib
from collections import Counter

import pytest

from doorlog.door.data import (
    ACTION_POINTS,
    ACTIONS,
    BOX_COLUMNS,
    BadBox,
    BadCoordinate,
    BadRow,
    DataError,
    Door,
    EmptyBox,
    HandleOutsideDoor,
    MissingColumn,
    UnknownLabel,
    doors_from_rows,
    load_doors,
)
from doorlog.errors import DoorlogError

DOORS_CSV = pathlib.Path(__file__).resolve().parents[1] / "data" / "doors.csv"

HEADER = ("id,door_xmin,door_ymin,door_xmax,door_ymax,"
          "handle_xmin,handle_ymin,handle_xmax,handle_ymax,handle_type,action,action_point")
GOOD = "d1,0,0,100,200,80,90,95,110,lever,down,left"


def write(tmp_path: pathlib.Path, *rows: str, header: str = HEADER) -> pathlib.Path:
    path = tmp_path / "doors.csv"
    path.write_text("\n".join((header, *rows)) + "\n", encoding="utf-8")
    return path


def bad_row(tmp_path: pathlib.Path, row: str, **kwargs) -> DataError:
    """Load a file whose second door (spreadsheet row 3) is ``row``; return the error."""
    path = write(tmp_path, GOOD, row)
    with pytest.raises(DataError) as caught:
        load_doors(path, **kwargs)
    return caught.value


def assert_names(error: DataError, path_row: int, column: str | None) -> None:
    message = str(error)
    assert isinstance(error, DoorlogError)
    assert "doors.csv" in message
    assert f"row {path_row}" in message
    assert error.row == path_row
    assert error.column == column
    if column:
        assert f"column {column}" in message


# -- the shipped data ----------------------------------------------------------------


def test_shipped_data_loads_all_sixty_labelled_doors():
    doors = load_doors(DOORS_CSV)
    assert len(doors) == 60
    assert len({door.id for door in doors}) == 60
    assert all(door.action in ACTIONS and door.action_point in ACTION_POINTS for door in doors)


def test_shipped_data_has_the_class_counts_its_readme_gives():
    doors = load_doors(DOORS_CSV)
    assert Counter(d.action for d in doors) == {
        "down": 30, "out": 13, "turncc": 9, "turnc": 6, "in": 1, "right": 1}
    assert Counter(d.action_point for d in doors) == {"center": 30, "left": 17, "right": 13}
    assert Counter(d.metadata["handle_type"] for d in doors)["lever"] == 30


def test_shipped_data_keeps_other_columns_as_metadata():
    first = load_doors(DOORS_CSV)[0]
    assert first.id == "dd000"
    assert (first.door.xmin, first.door.ymax) == (161.0, 902.0)
    assert (first.handle.width, first.handle.height) == (22.0, 37.0)
    assert first.metadata["source_image"].endswith("000c9e454bbf6d0d.jpg")
    assert first.metadata["label_confidence"] == "medium"
    assert set(first.metadata) == {"source_image", "image_width", "image_height",
                                   "handle_type", "label_confidence"}


def test_vocabularies_are_the_papers():
    assert len(ACTIONS) == 8 and len(set(ACTIONS)) == 8
    assert ACTION_POINTS == ("up", "down", "left", "right", "center")


# -- one test per kind of bad row -----------------------------------------------------


def test_missing_column_in_header_is_row_one(tmp_path):
    path = write(tmp_path, GOOD, header=HEADER.replace("handle_ymax", "handle_ymx"))
    with pytest.raises(MissingColumn) as caught:
        load_doors(path)
    assert_names(caught.value, 1, "handle_ymax")


def test_short_row_is_a_missing_column(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,80,90,95")
    assert isinstance(error, MissingColumn)
    assert_names(error, 3, "handle_ymax")


def test_row_longer_than_header(tmp_path):
    error = bad_row(tmp_path, GOOD.replace("d1", "d2") + ",extra")
    assert isinstance(error, BadRow)
    assert_names(error, 3, None)
    assert "13 cells" in str(error)


def test_empty_coordinate(tmp_path):
    error = bad_row(tmp_path, "d2,0,,100,200,80,90,95,110,lever,down,left")
    assert isinstance(error, BadCoordinate)
    assert_names(error, 3, "door_ymin")
    assert "empty" in str(error)


def test_non_numeric_coordinate(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,80,90,9five,110,lever,down,left")
    assert isinstance(error, BadCoordinate)
    assert_names(error, 3, "handle_xmax")
    assert "'9five' is not a number" in str(error)


@pytest.mark.parametrize("text", ["nan", "inf", "-Infinity"])
def test_non_finite_coordinate(tmp_path, text):
    error = bad_row(tmp_path, f"d2,0,0,{text},200,80,90,95,110,lever,down,left")
    assert isinstance(error, BadCoordinate)
    assert_names(error, 3, "door_xmax")


def test_x_min_not_below_x_max(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,95,90,95,110,lever,down,left")
    assert isinstance(error, EmptyBox)
    assert_names(error, 3, "handle_xmin")
    assert "must be below handle_xmax" in str(error)


def test_y_min_not_below_y_max(tmp_path):
    error = bad_row(tmp_path, "d2,0,300,100,200,80,90,95,110,lever,down,left")
    assert isinstance(error, EmptyBox)
    assert_names(error, 3, "door_ymin")


def test_handle_mostly_outside_the_door(tmp_path):
    # 6 of the handle's 20 pixels of width lie inside: 30%; it sticks out on the right.
    error = bad_row(tmp_path, "d2,0,0,100,200,94,90,114,110,lever,down,left")
    assert isinstance(error, HandleOutsideDoor)
    assert_names(error, 3, "handle_xmax")
    assert "only 30.0%" in str(error)


def test_handle_exactly_eighty_percent_inside_is_accepted(tmp_path):
    # The shipped row dd027 is exactly on the tolerance: 16 of 20 pixels inside.
    path = write(tmp_path, "d1,116,169,226,404,210,292,230,323,lever,down,left")
    assert load_doors(path)[0].handle.overlap_area(load_doors(path)[0].door) == 16 * 31
    with pytest.raises(HandleOutsideDoor):
        load_doors(path, min_inside=0.9)


def test_unknown_action(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,80,90,95,110,lever,push,left")
    assert isinstance(error, UnknownLabel)
    assert_names(error, 3, "action")
    assert "'push' is not one of in, out" in str(error)


def test_unknown_action_point(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,80,90,95,110,lever,down,middle")
    assert isinstance(error, UnknownLabel)
    assert_names(error, 3, "action_point")


def test_empty_label_on_training_data(tmp_path):
    error = bad_row(tmp_path, "d2,0,0,100,200,80,90,95,110,lever,,left")
    assert isinstance(error, UnknownLabel)
    assert_names(error, 3, "action")


def test_missing_label_column_on_training_data(tmp_path):
    header = HEADER.removesuffix(",action_point")
    path = write(tmp_path, GOOD.removesuffix(",left"), header=header)
    with pytest.raises(MissingColumn) as caught:
        load_doors(path)
    assert_names(caught.value, 1, "action_point")


def test_duplicate_id(tmp_path):
    error = bad_row(tmp_path, GOOD)
    assert isinstance(error, BadRow)
    assert_names(error, 3, "id")
    assert "already used on row 2" in str(error)


def test_empty_id(tmp_path):
    error = bad_row(tmp_path, GOOD.replace("d1", " "))
    assert isinstance(error, BadRow)
    assert_names(error, 3, "id")


def test_row_numbers_count_blank_lines_as_a_spreadsheet_does(tmp_path):
    path = write(tmp_path, GOOD, "", "d2,0,0,100,200,80,90,95,110,lever,jump,left")
    with pytest.raises(UnknownLabel) as caught:
        load_doors(path)
    assert caught.value.row == 4


def test_empty_file(tmp_path):
    path = tmp_path / "doors.csv"
    path.write_text("", encoding="utf-8")
    with pytest.raises(MissingColumn) as caught:
        load_doors(path)
    assert caught.value.row == 1


# -- doors to predict and rows from Python ----------------------------------------------


def test_unlabelled_doors_may_leave_labels_empty_or_out(tmp_path):
    path = write(tmp_path, "d1,0,0,100,200,80,90,95,110,lever,,")
    (door,) = load_doors(path, require_labels=False)
    assert door.action is None and door.action_point is None
    header = HEADER.removesuffix(",action,action_point")
    path = write(tmp_path, "d1,0,0,100,200,80,90,95,110,lever", header=header)
    assert load_doors(path, require_labels=False)[0].action is None


def test_unlabelled_doors_still_reject_unknown_labels(tmp_path):
    path = write(tmp_path, "d1,0,0,100,200,80,90,95,110,lever,open,")
    with pytest.raises(UnknownLabel):
        load_doors(path, require_labels=False)


def row(**changes) -> dict:
    base = {"id": "p1", "door_xmin": 0, "door_ymin": 0, "door_xmax": 100, "door_ymax": 200,
            "handle_xmin": 80, "handle_ymin": 90, "handle_xmax": 95.5, "handle_ymax": "110",
            "action": "turnc", "action_point": "center", "colour": "red"}
    return base | changes


def test_rows_from_python_accept_numbers_and_keep_extra_keys():
    (door,) = doors_from_rows([row()])
    assert isinstance(door, Door)
    assert door.handle.xmax == 95.5 and door.handle.ymax == 110.0
    assert door.metadata == {"colour": "red"}


def test_rows_from_python_are_named_by_their_position_from_zero():
    with pytest.raises(BadCoordinate) as caught:
        doors_from_rows([row(), row(id="p2", door_xmax=True)], source="my_doors")
    assert caught.value.row == 1
    assert str(caught.value).startswith("my_doors[1], column door_xmax:")


def test_rows_from_python_missing_key():
    bad = row()
    del bad["door_ymax"]
    with pytest.raises(MissingColumn) as caught:
        doors_from_rows([bad])
    assert (caught.value.row, caught.value.column) == (0, "door_ymax")
    assert str(caught.value).startswith("rows[0], column door_ymax:")


def test_the_id_is_optional_and_a_row_without_one_is_called_by_its_name(tmp_path):
    header = HEADER.removeprefix("id,")
    path = write(tmp_path, GOOD.removeprefix("d1,"), "", GOOD.removeprefix("d1,"),
                 header=header)
    assert [d.id for d in load_doors(path)] == ["row 2", "row 4"]
    no_ids = [{k: v for k, v in row().items() if k != "id"}] * 2
    assert [d.id for d in doors_from_rows(no_ids)] == ["0", "1"]


@pytest.mark.parametrize("handle, problem", [
    ((0, 90, 1e-300, 110), "the handle box is only 1e-300 wide"),
    ((80, 90, 95, 90 + 5e-8), "the handle box is only 5e-08 high"),
])
def test_a_box_too_small_to_measure_is_a_bad_box(handle, problem):
    with pytest.raises(BadBox, match=problem) as caught:
        doors_from_rows([row(**dict(zip(("handle_xmin", "handle_ymin", "handle_xmax",
                                         "handle_ymax"), handle, strict=True)))])
    assert str(caught.value).startswith("rows[0]: ")


def test_a_box_of_tiny_coordinates_is_bad_however_it_is_proportioned():
    # the reproducer of issue 12: this door's area underflowed, and 0/0 crashed
    tiny = dict(zip(BOX_COLUMNS, (0, 0, 1e-300, 1e-300) * 2, strict=True))
    with pytest.raises(BadBox, match="the door box is only 1e-300 wide"):
        doors_from_rows([tiny])


def test_a_box_whose_side_overflows_is_a_bad_box():
    huge = row(door_xmin=-1.5e308, door_xmax=1.5e308, handle_xmin=-1e308, handle_xmax=1e308)
    with pytest.raises(BadBox, match="the door box is too large"):
        doors_from_rows([huge])


def test_a_handle_inside_a_huge_door_is_measured_without_overflow():
    # areas of 1e300-pixel sides overflow to inf (inf/inf = nan passed the old check)
    big = row(door_xmin=0, door_ymin=0, door_xmax=1e300, door_ymax=1e300,
              handle_xmin=0.5e300, handle_ymin=0, handle_xmax=2e300, handle_ymax=1e299)
    with pytest.raises(HandleOutsideDoor, match="only 33.3%"):
        doors_from_rows([big])


def test_the_first_failing_row_is_reported_whatever_check_fails_there(tmp_path):
    # row 3 has a bad label (a late check), row 4 an empty box (an early one)
    path = write(tmp_path, GOOD, "d2,0,0,100,200,80,90,95,110,lever,jump,left",
                 "d3,0,0,0,200,80,90,95,110,lever,down,left")
    with pytest.raises(UnknownLabel) as caught:
        load_doors(path)
    assert caught.value.row == 3
    # within a row, the checks' order: the door box before the handle, boxes before labels
    path = write(tmp_path, "d2,0,0,0,200,80,90,9five,110,lever,jump,left")
    with pytest.raises(EmptyBox, match="door_xmin"):
        load_doors(path)


def test_rows_from_python_unlabelled():
    (door,) = doors_from_rows([row(action=None, action_point="")], require_labels=False)
    assert door.action is None and door.action_point is None


def test_unreadable_files_are_data_errors(tmp_path):
    with pytest.raises(DataError, match="cannot read the file"):
        load_doors(tmp_path / "absent.csv")
    path = tmp_path / "latin1.csv"
    path.write_bytes((HEADER + "\n" + GOOD.replace("lever", "l\xe9ver") + "\n").encode("latin-1"))
    with pytest.raises(DataError, match="not UTF-8"):
        load_doors(path)


def test_the_experiment_defaults_to_the_doors_shipped_in_the_package() -> None:
    from doorlog.door.data import shipped_doors

    shipped = shipped_doors()
    assert shipped.is_file() and "doorlog" in shipped.parts
    assert shipped.read_bytes() == DOORS_CSV.read_bytes()
