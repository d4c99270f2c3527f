"""The Examples sections of the public docstrings run, and say what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

from test_architecture import _modules

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _with_examples() -> list[str]:
    modules = []
    for module, path in _modules().items():
        if ">>>" in path.read_text(encoding="utf-8"):
            modules.append(module)
    return modules


@pytest.mark.parametrize("module", _with_examples())
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=FLAGS, verbose=False)
    assert result.attempted > 0 and result.failed == 0
