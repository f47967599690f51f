"""Output directories, checked before any work: a run or a mission must not end by
finding that it cannot write what it did."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["OutputError", "prepare_output_dir", "write_atomic"]


class OutputError(OSError):
    """An output that could not be written: the message names the option, the directory and the file."""


def prepare_output_dir(path: str | Path, option: str = "--out", error: type[Exception] = ValueError) -> Path:
    """Create `path` (and its parents) if need be and check that files can be written in
    it; anything in the way raises `error` with one line naming the option and the path."""
    out = Path(path)
    try:
        if out.exists() and not out.is_dir():
            raise error(f"{option} {out}: exists and is not a directory")
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise error(f"{option} {out}: cannot write there ({exc.strerror or exc})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise error(f"{option} {out}: cannot write there (permission denied)")
    return out


def write_atomic(path: str | Path, write, option: str = "--out") -> Path:
    """Write `path` whole or not at all: `write(temporary)` writes a file beside it (same
    directory and suffix, so that savefig and savez keep their format), which then replaces
    `path` in one rename. A failure (a full disk) removes the temporary file and raises
    OutputError naming the option, the directory and the file; `path` is left as it was."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise OutputError(f"{option} {path.parent}: cannot write {path.name} ({exc.strerror or exc})") from None
    return path
