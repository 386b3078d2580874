"""Atomic file writing: every file armangle writes goes through a temporary file in the same
folder and a rename, so an existing file is either replaced whole or left untouched (an
interrupted write leaves no half file behind); and the check that a file argument is a path."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ..errors import OutputFileError

__all__ = ["atomic_path", "as_file_path"]


def as_file_path(value, error=OutputFileError, name: str = "path") -> Path:
    """``value`` (a str or an os.PathLike, not empty) as a Path; else ``error`` (a library error
    class taking the message) naming ``name``."""
    if isinstance(value, bytes):
        value = os.fsdecode(value)
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value):
        raise error(f"{name} must be a file path (a str or os.PathLike), got {value!r:.60}")
    return Path(value)


def _mode(path: Path) -> int:
    """The existing file's permissions, or those a new file gets (0666 less the umask)."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) to write to; renamed onto ``path`` when
    the block ends without an exception, deleted otherwise. The parent folder must exist
    (:class:`~planner.errors.OutputFileError` otherwise, as for any file that cannot be written)."""
    path = as_file_path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    except OSError as exc:
        raise OutputFileError(f"cannot write {path}: {exc.strerror or exc}", path=str(path)) from exc
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        try:
            os.chmod(tmp, _mode(path))  # mkstemp makes 0600: give it the mode a plain open() would
            os.replace(tmp, path)
        except OSError as exc:
            raise OutputFileError(f"cannot write {path}: {exc.strerror or exc}", path=str(path)) from exc
    finally:
        tmp.unlink(missing_ok=True)
