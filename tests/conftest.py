"""Shared test fixtures: where the (optional) shared reference corpora live."""

from __future__ import annotations

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


def shared_dir(name: str) -> pathlib.Path:
    """A folder of ../shared, or skip the test when the checkout has none beside it."""
    path = SHARED / name
    if not path.is_dir():
        pytest.skip(f"reference corpus {path} is not beside this checkout")
    return path
