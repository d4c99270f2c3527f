"""Field files: the official CSV and workbooks, limits written in a file or recognised by
content, every bad input, and fuzzing."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sample_fields import BAD_CSV, GOOD
from uavplan.errors import InstanceError
from uavplan.formats import csv_text, load_instance, parse_limits, read_xlsx, write_csv
from uavplan.instance import KIND_A, KIND_B, KIND_H, KIND_V, PRESETS, Limits, preset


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


def test_round_trip(tmp_path, dataset2):
    path = tmp_path / "copy.csv"
    write_csv(dataset2, path)
    again = load_instance(path)
    assert again.limits == dataset2.limits and again.limits_origin == "file"
    np.testing.assert_array_equal(again.coordinates, dataset2.coordinates)
    np.testing.assert_array_equal(again.kinds, dataset2.kinds)
    np.testing.assert_array_equal(again.unreliable, dataset2.unreliable)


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


def test_parse_limits():
    assert parse_limits("25,15,20,25,30,0.001") == PRESETS["gmcm2019-1"]
    with pytest.raises(InstanceError, match="six numbers"):
        parse_limits("1,2,3")
    with pytest.raises(InstanceError, match="empty"):
        parse_limits("")


def test_unknown_suffix_and_missing_file(tmp_path):
    with pytest.raises(InstanceError, match="unknown file type"):
        (tmp_path / "f.txt").write_text("x")
        load_instance(tmp_path / "f.txt")
    with pytest.raises(InstanceError, match="cannot read field file"):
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
    instance = read_xlsx(path)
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
        if not data:
            break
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


# -- which limits apply ---------------------------------------------------------------------------

ATTACHMENT_NAMES = {1: "附件1：数据集1-参数1.xlsx", 2: "附件2：数据集2-终稿.xlsx"}


@pytest.mark.parametrize("number", [1, 2])
@pytest.mark.parametrize("name", ["attachment", "short", "arbitrary", "misleading"])
def test_official_workbooks_get_their_limits_whatever_their_name(tmp_path, data_dir, number, name):
    file_name = {"attachment": ATTACHMENT_NAMES[number], "short": f"附件{number}.xlsx", "arbitrary": "field.xlsx",
                 "misleading": f"dataset{3 - number}.xlsx"}[name]
    path = tmp_path / file_name
    path.write_bytes((data_dir / f"gmcm2019-f-dataset{number}.xlsx").read_bytes())
    instance = load_instance(path)
    assert instance.limits == PRESETS[f"gmcm2019-{number}"] and instance.limits_origin == "dataset"


def test_a_file_name_never_chooses_limits(tmp_path):
    path = tmp_path / "my-dataset-2020.csv"
    path.write_text(GOOD, encoding="utf-8")
    instance = load_instance(path)
    assert instance.limits == PRESETS["gmcm2019-1"] and instance.limits_origin == "assumed"


def test_limits_written_in_the_file_are_read_back(tmp_path):
    from uavplan.experiments.generate import generate_field

    field = generate_field(300, 4, limits=preset("gmcm2019-2")).instance
    path = tmp_path / "generated.csv"
    write_csv(field, path)
    assert path.read_text().startswith("# uavplan field:")
    again = load_instance(path)
    assert again.limits == preset("gmcm2019-2") and again.limits_origin == "file"
    np.testing.assert_array_equal(again.coordinates, field.coordinates)
    # Explicit limits win over the file's.
    assert load_instance(path, preset="gmcm2019-1").limits == preset("gmcm2019-1")
    custom = Limits(30, 20, 25, 30, 35, 0.001)
    path.write_text(csv_text(field.with_options(limits=custom)))
    assert load_instance(path).limits == custom


@pytest.mark.parametrize("comment, expected", [
    ("# limits: alpha1=20", "lacks alpha2"),
    ("# limits: preset=nope", "unknown preset 'nope'"),
    ("# limits: alpha1=x alpha2=1 beta1=1 beta2=1 theta=1 delta=0.001", "alpha1 is not a number"),
    ("# limits: alpha1=1 alpha2=1 beta1=1 beta2=1 theta=1 delta=0", "delta must be positive"),
    ("# limits: alpha1", "expected NAME=VALUE"),
])
def test_bad_limits_comment(tmp_path, comment, expected):
    path = tmp_path / "field.csv"
    path.write_text(comment + "\n" + GOOD, encoding="utf-8")
    with pytest.raises(InstanceError, match=expected) as error:
        load_instance(path)
    assert "row 1" in str(error.value)


def test_datasets_by_name_and_limits_arguments(dataset1):
    assert load_instance("gmcm2019-2").limits == preset("gmcm2019-2")
    assert load_instance("gmcm2019-1", limits=(20, 10, 15, 20, 20, 0.001)).limits == preset("gmcm2019-2")
    with pytest.raises(InstanceError, match="for a preset use preset='gmcm2019-2'"):
        load_instance("gmcm2019-1", limits="gmcm2019-2")
    with pytest.raises(InstanceError, match="not both"):
        load_instance("gmcm2019-1", limits=preset("gmcm2019-1"), preset="gmcm2019-2")


def test_shifted_workbook_columns_are_refused(tmp_path):
    shifted = ["编号", "Y坐标（单位:m）", "X坐标（单位: m）", "Z坐标（单位: m）", "校正点类型", "第三问点标记"]
    rows = [NOTE, shifted, [0, 0, 0, 0, "A点", 0], [1, 10, 0, 0, 1, 1], [3, 30, 0, 0, "B点", 0]]
    path = tmp_path / "shifted.xlsx"
    path.write_bytes(_workbook_bytes(rows))
    with pytest.raises(InstanceError, match="column B header"):
        load_instance(path)


def test_coordinates_whose_distances_overflow_are_refused(tmp_path, capsys):
    from commands import run_cli

    path = tmp_path / "huge.csv"
    path.write_text("id,x,y,z,kind\n0,0,0,0,A\n1,1e308,0,0,V\n2,9000,0,0,B\n")
    code, _, err = run_cli(capsys, "evaluate", path, "--route", "0,1,2")
    assert code == 2 and "row 3" in err and "distances between such points overflow" in err
    assert "RuntimeWarning" not in err and len(err.strip().splitlines()) == 1
    import numpy as np
    import pytest

    from uavplan.errors import InstanceError
    from uavplan.instance import PRESETS, Instance

    with pytest.raises(InstanceError, match="point 1: coordinate beyond 1,000,000,000 m"):
        Instance(np.array([[0, 0, 0], [0, 2e9, 0], [9000, 0, 0]]), [0, 1, 3], [0, 0, 0], [0, 1, 2],
                 PRESETS["gmcm2019-1"])


def test_a_workbook_with_its_kind_and_flag_columns_swapped_is_refused(tmp_path, capsys):
    import openpyxl

    from commands import run_cli

    book = openpyxl.Workbook()
    sheet = book.active
    sheet.append(["编号", "X坐标", "Y坐标", "Z坐标", "第三问点标记", "校正点标记"])
    for row in ([0, 0, 0, 0, 0, "A点"], [1, 5000, 0, 0, 0, 1], [2, 9000, 0, 0, 0, "B点"]):
        sheet.append(row)
    path = tmp_path / "swapped.xlsx"
    book.save(path)
    code, _, err = run_cli(capsys, "solve", path)
    assert code == 2 and "column E header '第三问点标记'" in err and "missing A" not in err
