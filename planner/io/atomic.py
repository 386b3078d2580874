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
            os.replace(tmp, path)
        except OSError as exc:
            raise OutputFileError(f"cannot write {path}: {exc.strerror or exc}", path=str(path)) from exc
    finally:
        tmp.unlink(missing_ok=True)
