"""Module-level tables are read-only (CONTRIBUTING: constants are immutable), so no
caller can change what every later Program sees."""

from __future__ import annotations

import importlib
import pkgutil

import numpy as np
import pytest

import doorlog

OTHERS = ("doorlog.kc", "doorlog.lfi", "doorlog.compilation", "doorlog.door.distributed",
          "doorlog.door.sources")
"""Checked by their owners (kc.circuit's COMPILERS is filled on first use)."""


def public_tables() -> list[tuple[str, str, object]]:
    found = []
    for info in pkgutil.walk_packages(doorlog.__path__, "doorlog."):
        if info.name.startswith(OTHERS):
            continue
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if name.isupper() and not name.startswith("_") and isinstance(
                    value, dict | list | set | np.ndarray):
                found.append((info.name, name, value))
    return found


def test_no_public_table_is_mutable():
    mutable = [f"{module}.{name}" for module, name, value in public_tables()
               if not isinstance(value, np.ndarray) or value.flags.writeable]
    assert mutable == []


@pytest.mark.parametrize("module,name", [
    ("doorlog.grounding.builtins", "BUILTINS"), ("doorlog.grounding.builtins", "CONTROL"),
    ("doorlog.grounding.builtins", "DATABASE_BUILTINS"), ("doorlog.operators", "INFIX"),
    ("doorlog.door.experiment", "METHODS"), ("doorlog.door.data", "CLASSES"),
    ("doorlog.loader", "DIRECTIVES"), ("doorlog.program", "EVIDENCE_VALUES")])
def test_the_registries_refuse_changes(module, name):
    table = getattr(importlib.import_module(module), name)
    with pytest.raises(TypeError):
        table["x"] = None
    assert len(table) > 0


def test_the_builtin_registry_is_complete_and_its_instantiation_tests_read_only():
    from doorlog.grounding.builtins import BUILTINS, INSTANTIATION_TESTS

    assert {("is", 2), ("<", 2), ("=:=", 2), ("between", 3)} <= set(BUILTINS)
    assert ("var", 1) in INSTANTIATION_TESTS and not hasattr(INSTANTIATION_TESTS, "add")


def test_the_combination_arrays_are_read_only():
    from doorlog.door.noise import COMBINATIONS

    with pytest.raises(ValueError):
        COMBINATIONS[0, 0] = 1
