"""Every program of ../shared/conformance against ProbLog 2.3's answers (1e-9)."""

from __future__ import annotations

import json

import pytest
from conftest import SHARED, shared_dir

from doorlog import DoorlogError, Program

EXPECTED_FILE = SHARED / "conformance" / "expected.json"
EXPECTED = json.loads(EXPECTED_FILE.read_text()) if EXPECTED_FILE.exists() else {}
NAMES = sorted(EXPECTED) or ["<no corpus>"]


@pytest.mark.parametrize("knowledge", ["bdd"])
@pytest.mark.parametrize("name", NAMES)
def test_conformance(name: str, knowledge: str) -> None:
    corpus = shared_dir("conformance")
    expected = EXPECTED[name]
    if expected["status"] == "error":
        with pytest.raises(DoorlogError) as info:
            Program.from_file(corpus / name).query(knowledge=knowledge)
        assert type(info.value).__name__ == expected["error"], str(info.value)
        return
    got = Program.from_file(corpus / name).query(knowledge=knowledge)
    assert set(got) == set(expected["results"])
    for atom, probability in expected["results"].items():
        assert got[atom] == pytest.approx(probability, abs=1e-9), atom
