"""The git revision of the source tree quadarc runs from, when it runs from a checkout (an
editable install): what a saved run records beside the version, so that a run can be traced to
the code that flew it."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

__all__ = ["git_revision"]


@functools.lru_cache(maxsize=1)
def git_revision() -> str | None:
    """The commit of the checkout holding this package, with ``-dirty`` when files differ from
    it; None when the package is not in a git checkout or git is not there."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}-dirty" if dirty else head or None
