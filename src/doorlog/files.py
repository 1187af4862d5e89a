"""Writing output files so that a failure never leaves a half-written one."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from doorlog.errors import InvalidFileError


def check_writable(path: str | Path) -> None:
    """Raise InvalidFileError now if ``path`` could not be written later: its
    folder is missing or read-only, or it is a folder.  A command checks its
    output paths before a long run, not after."""
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        raise InvalidFileError(f"Cannot write {target}: it is a folder")
    if not folder.is_dir():
        raise InvalidFileError(f"Cannot write {target}: no folder {folder}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidFileError(f"Cannot write {target}: the folder {folder} is not writable")


def write_atomically(path: str | Path, data: str | bytes | Iterable[str]) -> None:
    """Write ``data`` (or its pieces, as they come) to a temporary file beside
    ``path``, then rename it over ``path``: a piece that fails to come leaves
    ``path`` as it was.

    The file gets the mode a plain ``open(path, "w")`` would give it: an existing
    file's own, else 0666 less the umask (a temporary file is created 0600, and
    a rename keeps that).
    """
    import tempfile  # only on the way out: it costs start-up time every command pays

    target = Path(path)
    mode = "wb" if isinstance(data, bytes) else "w"
    try:
        handle, temporary = tempfile.mkstemp(dir=target.parent or ".", prefix=f".{target.name}.")
    except OSError as error:
        raise InvalidFileError(f"Cannot write {target}: {error.strerror}") from None
    try:
        os.chmod(temporary, _file_mode(target))
        with os.fdopen(handle, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as out:
            out.writelines([data] if isinstance(data, str | bytes) else data)
        os.replace(temporary, target)
    except OSError as error:
        Path(temporary).unlink(missing_ok=True)
        raise InvalidFileError(f"Cannot write {target}: {error.strerror}") from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _file_mode(target: Path) -> int:
    try:
        return target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)  # the only way to read it; set straight back
        os.umask(umask)
        return 0o666 & ~umask
