"""Solution files (uavplan.formats.solutions): a key given twice is refused, naming both lines."""

from __future__ import annotations

import pytest

from commands import run_cli
from uavplan.errors import InstanceError
from uavplan.formats.solutions import parse_solution_text

ROUTE = "0,503,69,506,28,183,194,450,594,397,612"


@pytest.mark.parametrize("text, line", [
    (f"ROUTE: {ROUTE}\nROUTE: 0,612\n", "line 2: a second ROUTE line (the first is line 1)"),
    (f"LENGTH: 103516.9\nROUTE: {ROUTE}\nlength: 1\n", "line 3: a second LENGTH line (the first is line 1)"),
])
def test_a_key_given_twice_is_refused(text, line):
    with pytest.raises(InstanceError, match=line.replace("(", r"\(").replace(")", r"\)")):
        parse_solution_text(text, "s.sol")


def test_two_routes_give_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "s.sol"
    path.write_text(f"ROUTE: {ROUTE}\nROUTE: 0,612\n")
    code, out, err = run_cli(capsys, "verify", "gmcm2019-1", path)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "a second ROUTE line" in err
    path.write_text(f"ROUTE: {ROUTE}\n")
    assert run_cli(capsys, "verify", "gmcm2019-1", path)[0] == 0
