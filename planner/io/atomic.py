"""Atomic file writing: every file armangle writes goes through a temporary file in the same
folder and a rename, so an existing file is either replaced whole or left untouched (an
interrupted write leaves no half file behind)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ..errors import OutputFileError

__all__ = ["atomic_path"]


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
    path = Path(path)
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
