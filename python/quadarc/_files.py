"""Files written so that nothing is lost, nothing is left half-written and nothing lands outside
the folder it was asked for. A leaf: quadarc.result (run files), quadarc.report (tables),
quadarc.experiment (reproduce) and quadarc.cli (run, faults) write through it.

- ``atomic_write(path, fill)``: ``fill`` writes a temporary file beside ``path`` (same
  directory, so the same file system), which is flushed, fsynced and ``os.replace``d onto
  ``path``; the directory is fsynced after. An exception (KeyboardInterrupt included) removes the
  temporary file and leaves whatever was at ``path`` untouched.
- ``check_writable(folder)``: the folder exists (created if need be) and takes a new file.
- ``safe_stem(name)``: a name turned into a file stem that is never a path (the rule is in its
  docstring and in docs/files.md).
- ``Staged(root)``: a whole output written into a hidden folder inside ``root`` and moved into
  ``root`` file by file at the end (``commit``), files named ``last`` removed from ``root`` first and
  moved in last; Ctrl-C is held back during the moves; an abort removes the hidden folder.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import tempfile
import threading
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterator, Sequence

__all__ = ["DEFAULT_STEM", "Staged", "atomic_write", "check_writable", "fsync_dir", "safe_stem", "write_text"]

#: The stem of an output whose name leaves nothing after ``safe_stem``.
DEFAULT_STEM = "run"
#: The longest stem ``safe_stem`` returns (file systems allow 255 bytes; suffixes are added).
MAX_STEM = 100
_SAFE = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-")


def safe_stem(name: str, default: str = DEFAULT_STEM) -> str:
    """``name`` as a file stem: every character other than an ASCII letter, digit, ``.``, ``-``
    or ``_`` becomes ``_`` (so ``/`` and ``\\`` never survive), leading dots are dropped (no
    ``..``, no hidden file), at most MAX_STEM characters are kept, and an empty result is
    ``default``."""
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, got {type(name).__name__}")
    stem = "".join(c if c in _SAFE else "_" for c in name).lstrip(".")[:MAX_STEM]
    return stem or default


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


def check_writable(folder: Path) -> Path:
    """Create ``folder`` (and its parents) if need be and check that a file can be created in
    it, by creating and removing one: an OSError naming it otherwise. Returns ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".quadarc-probe-{secrets.token_hex(6)}.tmp"
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    os.unlink(tmp)
    return folder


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


@contextlib.contextmanager
def _sigint_held() -> Iterator[None]:
    """Hold back SIGINT (Ctrl-C) inside the block and raise KeyboardInterrupt after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[Any] = []
    try:
        previous = signal.signal(signal.SIGINT, lambda *a: caught.append(a))
    except (ValueError, OSError):  # pragma: no cover - no signals here
        yield
        return
    try:
        yield
    finally:
        # None: a handler installed from C, which Python cannot put back; its own default then.
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


class Staged:
    """An output folder written whole or not at all, as far as a rename allows.

    ``Staged(root)`` creates ``root`` (and its parents) and a hidden folder inside it; that is
    also the check that ``root`` is a writable folder (an OSError otherwise). Write into
    ``.path``; ``commit(last)`` then moves every file into the same place under ``root``: the
    files named in ``last`` are removed from ``root`` first and moved last, so a ``root`` that
    holds them holds a complete output. ``abort()`` (or leaving a ``with`` block by an exception)
    removes the hidden folder and leaves ``root`` as it was.
    """

    PREFIX = ".quadarc-staging-"

    def __init__(self, root: Path):
        root = Path(root)
        root.mkdir(parents=True, exist_ok=True)
        self.root = root.resolve()
        self.path = Path(tempfile.mkdtemp(dir=self.root, prefix=self.PREFIX))

    def __enter__(self) -> "Staged":
        return self

    def __exit__(self, kind: Any, *rest: Any) -> None:
        if kind is not None:
            self.abort()

    def abort(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)

    def commit(self, last: Sequence[str] = ()) -> list[Path]:
        """Move the staged files into ``root``; the paths they now have, in the staged order
        (sorted, ``last`` at the end)."""
        files = sorted(p.relative_to(self.path) for p in self.path.rglob("*") if p.is_file() or p.is_symlink())
        late = [Path(n) for n in last]
        order = [f for f in files if f not in late] + [f for f in late if f in files]
        for f in order:
            target = self.root / f
            if not target.parent.resolve().is_relative_to(self.root):
                raise ValueError(f"{target} is outside the output folder {self.root}")
            with open(self.path / f, "rb") as fh:
                os.fsync(fh.fileno())
        dirs = {self.root} | {(self.root / f).parent for f in order}
        with _sigint_held():
            for f in late:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(self.root / f)
            fsync_dir(self.root)
            for d in sorted(dirs):
                d.mkdir(parents=True, exist_ok=True)
            for f in order:
                os.replace(self.path / f, self.root / f)
            for d in sorted(dirs):
                fsync_dir(d)
            self.abort()
        return [self.root / f for f in order]
