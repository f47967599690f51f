"""Reading input files: regular files only, up to a size cap, as text that names its file.

A FIFO would block the reader forever and a device such as /dev/zero never ends; a
multi-gigabyte file would be read whole before TOML could refuse it. Every file the
package reads on a user's word (scenarios, campaigns, their base scenarios, signing
keys) goes through `read_input`, which refuses those with one line naming the file.
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path
from typing import Any

__all__ = ["MAX_INPUT_BYTES", "read_input", "read_toml"]

# Far above any scenario a user writes: 10^5 attackers' positions and velocities take
# about 10 MB of TOML.
MAX_INPUT_BYTES = 16 * 1024 * 1024

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def read_input(path: str | Path, error: type[Exception] = ValueError, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of `path`, a regular file of at most `limit` bytes; anything else raises
    `error` with one line naming the file and the reason."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # opening a FIFO must not wait for a writer
    except FileNotFoundError:
        raise error(f"{p}: no such file") from None
    except OSError as exc:
        raise error(f"{p}: cannot read it ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = next((name for test, name in _KINDS if test(info.st_mode)), "not a regular file")
            raise error(f"{p}: not a regular file ({kind})")
        if info.st_size > limit:
            raise error(f"{p}: {info.st_size} bytes, more than the {limit} an input file may have")
        with os.fdopen(os.dup(fd), "rb") as f:
            data = f.read(limit + 1)
        if len(data) > limit:  # it grew while being read
            raise error(f"{p}: more than the {limit} bytes an input file may have")
        return data
    finally:
        os.close(fd)


def read_toml(path: str | Path, error: type[Exception] = ValueError) -> dict[str, Any]:
    """A TOML file read by `read_input`; not UTF-8, not TOML or nested beyond Python's
    recursion limit raises `error` naming the file."""
    data = read_input(path, error)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{path}: not valid TOML: arrays or tables nested too deeply") from None
