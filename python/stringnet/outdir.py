"""Output directories, checked before any work: a run or a mission must not end by
finding that it cannot write what it did."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["prepare_output_dir"]


def prepare_output_dir(path: str | Path, option: str = "--out", error: type[Exception] = ValueError) -> Path:
    """Create `path` (and its parents) if need be and check that files can be written in
    it; anything in the way raises `error` with one line naming the option and the path."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise error(f"{option} {out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise error(f"{option} {out}: cannot write there ({exc.strerror or exc})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise error(f"{option} {out}: cannot write there (permission denied)")
    return out
