"""The docstrings' examples, run against the doorlog that is installed.

They are collected from the imported package (not from ``src/`` by path), so
they test the same modules as every other test, editable install or not.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import doorlog

MODULES = sorted(info.name for info in pkgutil.walk_packages(doorlog.__path__, "doorlog."))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_examples_are_found() -> None:
    attempted = sum(doctest.testmod(importlib.import_module(name)).attempted
                    for name in ("doorlog", "doorlog.program", "doorlog.grounding.sld"))
    assert attempted >= 5
