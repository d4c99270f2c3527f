"""Instances and loaders: official files, every bad input, and fuzzing."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uavplan.errors import InstanceError
from uavplan.instance import (
    KIND_A, KIND_B, KIND_H, KIND_V, PRESETS, Limits, infer_preset_name, load_csv, load_instance,
    load_xlsx, parse_limits, preset, write_csv,
)


def test_official_csv_and_xlsx_agree(data_dir):
    for number in (1, 2):
        csv_instance = load_instance(data_dir / f"gmcm2019-f-dataset{number}.csv")
        xlsx_instance = load_instance(data_dir / f"gmcm2019-f-dataset{number}.xlsx")
        assert csv_instance.n == xlsx_instance.n == (613 if number == 1 else 327)
        np.testing.assert_array_equal(csv_instance.coordinates, xlsx_instance.coordinates)
        np.testing.assert_array_equal(csv_instance.kinds, xlsx_instance.kinds)
        np.testing.assert_array_equal(csv_instance.unreliable, xlsx_instance.unreliable)
        np.testing.assert_array_equal(csv_instance.ids, xlsx_instance.ids)
        assert csv_instance.limits == xlsx_instance.limits == PRESETS[f"gmcm2019-{number}"]
        assert csv_instance.kinds[0] == KIND_A and csv_instance.kinds[-1] == KIND_B


def test_official_counts(dataset1):
    assert int(np.count_nonzero(dataset1.kinds == KIND_V)) == 305
    assert int(np.count_nonzero(dataset1.kinds == KIND_H)) == 306
    assert int(dataset1.unreliable.sum()) == 148


def test_presets_and_inference():
    assert preset("gmcm2019-2") == Limits(20, 10, 15, 20, 20, 0.001)
    assert infer_preset_name("gmcm2019-f-dataset2.xlsx") == "gmcm2019-2"
    assert infer_preset_name("some/dir/gmcm2019-f-dataset1.csv") == "gmcm2019-1"
    assert infer_preset_name("field.csv") is None
    assert parse_limits("25,15,20,25,30,0.001") == PRESETS["gmcm2019-1"]


def test_leg_radius():
    limits = PRESETS["gmcm2019-1"]
    assert limits.leg_radius(KIND_V) == pytest.approx(15_000)
    assert limits.leg_radius(KIND_H) == pytest.approx(20_000)
    assert limits.leg_radius(KIND_B) == pytest.approx(30_000)


def test_round_trip(tmp_path, dataset2):
    path = tmp_path / "copy.csv"
    write_csv(dataset2, path)
    again = load_csv(path, dataset2.limits)
    np.testing.assert_array_equal(again.coordinates, dataset2.coordinates)
    np.testing.assert_array_equal(again.kinds, dataset2.kinds)
    np.testing.assert_array_equal(again.unreliable, dataset2.unreliable)


def test_instance_is_immutable(dataset1):
    with pytest.raises(ValueError):
        dataset1.coordinates[0, 0] = 1.0
    with pytest.raises(Exception):
        dataset1.turn_radius = 5.0


GOOD = "id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,10,0,0,V,1\n2,20,0,0,H,0\n3,30,0,0,B,0\n"

# (file text, the part of the message that must appear)
BAD_CSV = {
    "missing A": ("id,x,y,z,kind\n1,10,0,0,V\n3,30,0,0,B\n", "missing A point"),
    "missing B": ("id,x,y,z,kind\n0,0,0,0,A\n1,10,0,0,V\n", "missing B point"),
    "duplicate A": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,A\n3,30,0,0,B\n", "row 3: duplicate A point"),
    "duplicate B": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,B\n3,30,0,0,B\n", "row 4: duplicate B point"),
    "unknown kind": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,Q\n3,30,0,0,B\n", "row 3: unknown kind 'Q'"),
    "non-numeric coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,abc,0,V\n3,30,0,0,B\n", "row 3: y is not a number"),
    "NaN coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,nan,V\n3,30,0,0,B\n", "row 3: z is not a finite number"),
    "missing coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,,0,V\n3,30,0,0,B\n", "row 3: y is missing"),
    "duplicate id": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,V\n1,2,0,0,H\n3,30,0,0,B\n", "row 4: duplicate id 1"),
    "empty file": ("", "empty file"),
    "header only": ("id,x,y,z,kind,unreliable\n", "no data rows"),
    "bad header": ("a,b,c\n1,2,3\n", "row 1: header must be id,x,y,z,kind"),
    "short row": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0\n3,30,0,0,B\n", "row 3: expected at least 5 columns"),
    "bad flag": ("id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,1,0,0,V,maybe\n3,30,0,0,B,0\n", "row 3: unreliable flag"),
    "negative id": ("id,x,y,z,kind\n-1,0,0,0,A\n3,30,0,0,B\n", "row 2: id must be a non-negative integer"),
}


@pytest.mark.parametrize("case", sorted(BAD_CSV))
def test_bad_csv_gives_clear_error(tmp_path, case):
    text, expected = BAD_CSV[case]
    path = tmp_path / "field.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InstanceError) as error:
        load_instance(path)
    message = str(error.value)
    assert expected in message
    assert str(path) in message
    assert "\n" not in message


def test_good_csv_loads(tmp_path):
    path = tmp_path / "field.csv"
    path.write_text(GOOD, encoding="utf-8")
    instance = load_instance(path)
    assert instance.n == 4 and list(instance.kinds) == [KIND_A, KIND_V, KIND_H, KIND_B]
    assert list(instance.unreliable) == [False, True, False, False]


def test_negative_limits_and_unknown_preset():
    with pytest.raises(InstanceError, match="alpha2 must not be negative"):
        Limits(25, -1, 20, 25, 30, 0.001)
    with pytest.raises(InstanceError, match="delta must be positive"):
        Limits(25, 15, 20, 25, 30, 0)
    with pytest.raises(InstanceError, match="unknown preset 'nope'"):
        preset("nope")
    with pytest.raises(InstanceError, match="six numbers"):
        parse_limits("1,2,3")


def test_unknown_suffix_and_missing_file(tmp_path):
    with pytest.raises(InstanceError, match="unknown file type"):
        (tmp_path / "f.txt").write_text("x")
        load_instance(tmp_path / "f.txt")
    with pytest.raises(InstanceError, match="cannot read file"):
        load_instance(tmp_path / "absent.csv")


def _workbook_bytes(rows) -> bytes:
    import openpyxl

    workbook = openpyxl.Workbook()
    sheet = workbook.active
    for row in rows:
        sheet.append(list(row))
    buffer = io.BytesIO()
    workbook.save(buffer)
    return buffer.getvalue()


NOTE = ["说明：E列（校正点类型）：1表示垂直误差校正点，0表示水平误差校正点"]
HEADER = ["编号", "X坐标（单位: m）", "Y坐标（单位:m）", "Z坐标（单位: m）", "校正点类型", "第三问点标记"]


def test_xlsx_layout_variants(tmp_path):
    rows = [NOTE, HEADER, [0, 0, 0, 0, "A 点", 0], [1, 10, 0, 0, 1, 1, None, None], [2, 20, 0, 0, 0, 0],
            [3, 30, 0, 0, "B点", 0], [None, None]]
    path = tmp_path / "field.xlsx"
    path.write_bytes(_workbook_bytes(rows))
    instance = load_xlsx(path)
    assert list(instance.kinds) == [KIND_A, KIND_V, KIND_H, KIND_B]
    assert list(instance.unreliable) == [False, True, False, False]


@pytest.mark.parametrize("rows, expected", [
    ([NOTE, HEADER, [0, 0, 0, 0, "A点", 0], [1, 1, 0, 0, "x", 0], [2, 3, 0, 0, "B点", 0]], "row 4: unknown kind 'x'"),
    ([NOTE, HEADER, [0, 0, 0, 0, "A点", 0], [1, "one", 0, 0, 1, 0], [2, 3, 0, 0, "B点", 0]], "row 4: x is not a number"),
    ([NOTE, HEADER, [0, 0, 0, 0, "A点", 0], [1, 1, 0, 0, 1, 0]], "missing B point"),
    ([NOTE, HEADER], "no data rows"),
    ([NOTE], "no header row"),
])
def test_bad_xlsx_gives_clear_error(tmp_path, rows, expected):
    path = tmp_path / "bad.xlsx"
    path.write_bytes(_workbook_bytes(rows))
    with pytest.raises(InstanceError, match=expected):
        load_instance(path)


def _load_bytes(tmp_path_factory, data: bytes, suffix: str):
    path = tmp_path_factory.mktemp("fuzz") / f"input{suffix}"
    path.write_bytes(data)
    try:
        load_instance(path)
    except InstanceError as error:
        message = str(error)
        assert message and "\n" not in message and str(path) in message


FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(data=st.binary(max_size=400), suffix=st.sampled_from([".csv", ".xlsx"]))
def test_fuzz_random_bytes(tmp_path_factory, data, suffix):
    _load_bytes(tmp_path_factory, data, suffix)


@pytest.fixture(scope="module")
def official_bytes(data_dir):
    return {
        ".csv": (data_dir / "gmcm2019-f-dataset2.csv").read_bytes(),
        ".xlsx": (data_dir / "gmcm2019-f-dataset2.xlsx").read_bytes(),
    }


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(suffix=st.sampled_from([".csv", ".xlsx"]), edits=st.lists(
    st.tuples(st.floats(0, 1), st.integers(0, 255), st.sampled_from(["replace", "insert", "delete", "truncate"])),
    min_size=1, max_size=6))
def test_fuzz_mutated_official_files(tmp_path_factory, official_bytes, suffix, edits):
    data = bytearray(official_bytes[suffix])
    for position, value, action in edits:
        index = int(position * (len(data) - 1))
        if action == "replace":
            data[index] = value
        elif action == "insert":
            data.insert(index, value)
        elif action == "delete":
            del data[index]
        else:
            del data[index:]
            if not data:
                break
    _load_bytes(tmp_path_factory, bytes(data), suffix)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(row=st.integers(0, 326), column=st.integers(0, 5), value=st.one_of(
    st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x9fff), max_size=8),
    st.floats(allow_nan=False, allow_infinity=False), st.integers(-3, 2**64), st.none()))
def test_fuzz_mutated_workbook_cells(tmp_path_factory, data_dir, row, column, value):
    """Cell-level mutations of the official workbook keep the zip valid, reaching the parser."""
    import openpyxl

    workbook = openpyxl.load_workbook(data_dir / "gmcm2019-f-dataset2.xlsx")
    sheet = workbook.worksheets[0]
    sheet.cell(row=row + 3, column=column + 1, value=value)
    buffer = io.BytesIO()
    workbook.save(buffer)
    _load_bytes(tmp_path_factory, buffer.getvalue(), ".xlsx")
