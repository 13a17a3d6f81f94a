"""Files written so that nothing is lost, nothing is left half-written and nothing lands outside
the folder it was asked for. A leaf: quadarc.result writes run files through it.

- ``atomic_write(path, fill)``: ``fill`` writes a temporary file beside ``path`` (same
  directory, so the same file system), which is flushed, fsynced and ``os.replace``d onto
  ``path``; the directory is fsynced after. An exception (KeyboardInterrupt included) removes the
  temporary file and leaves whatever was at ``path`` untouched.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path
from typing import BinaryIO, Callable

__all__ = ["atomic_write", "fsync_dir", "write_text"]

#: The longest name part of a temporary file.
MAX_STEM = 100


def fsync_dir(path: Path) -> None:
    """fsync a directory, so that a rename in it survives a crash (where the system allows)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - a system without directory descriptors
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse fsync on directories
        pass
    finally:
        os.close(fd)


def atomic_write(path: Path, fill: Callable[[BinaryIO], None]) -> Path:
    """Write ``path`` through ``fill(file)`` atomically: all of it or, after any exception, the
    old content (or no file) as before. Returns ``path``."""
    path = Path(path)
    # Not mkstemp: its 0600 would outlive the rename; 0666 less the umask, as open() gives.
    tmp = path.parent / f".{path.name[:MAX_STEM]}.{secrets.token_hex(6)}.tmp"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fill(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(path.parent)
    return path


def write_text(path: Path, text: str) -> Path:
    """``text`` (UTF-8) into ``path`` atomically."""
    data = text.encode("utf-8")
    return atomic_write(path, lambda fh: fh.write(data))
