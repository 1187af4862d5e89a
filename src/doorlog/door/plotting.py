"""Saving the door application's figures: the one place that checks a plot's
path, finds matplotlib (an optional extra) and writes a figure atomically.

It imports no other door module, so the experiment report, the noise study and
the explanations can all use it without importing each other."""

from __future__ import annotations

import io
import pathlib
from types import ModuleType
from typing import Any

from doorlog.errors import DoorlogError, InvalidFileError
from doorlog.files import check_writable, write_atomically

PLOT_FORMATS = (".png", ".svg", ".pdf")
"""The formats a plot is written in, chosen by the file's extension."""

__all__ = ["PLOT_FORMATS", "check_plot_path", "file_pyplot", "require_matplotlib",
           "save_figure"]


def check_plot_path(path: str | pathlib.Path) -> None:
    """Before a run: a known format, matplotlib installed, a writable folder."""
    suffix = pathlib.Path(path).suffix.lower()
    if suffix not in PLOT_FORMATS:
        raise InvalidFileError(f"Cannot plot to {path}: the format comes from the extension, "
                               f"one of {', '.join(PLOT_FORMATS)}")
    require_matplotlib()
    check_writable(path)


def require_matplotlib() -> ModuleType:
    """The matplotlib module, or the error that says how to get it."""
    try:
        import matplotlib
    except ImportError:
        raise DoorlogError("--plot needs matplotlib: pip install 'doorlog[plot]'") from None
    return matplotlib


def file_pyplot(path: str | pathlib.Path) -> ModuleType:
    """matplotlib's pyplot on the file backend (Agg), once ``path`` is checked."""
    check_plot_path(path)
    require_matplotlib().use("Agg")
    from matplotlib import pyplot

    return pyplot


def save_figure(figure: Any, path: str | pathlib.Path) -> None:
    """Write ``figure`` in the format of ``path``'s extension, atomically (drawn
    in memory first, so a failure leaves no half-written file), and close it."""
    from matplotlib import pyplot

    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format=pathlib.Path(path).suffix.lower()[1:], dpi=80)
    finally:
        pyplot.close(figure)
    write_atomically(path, buffer.getvalue())
