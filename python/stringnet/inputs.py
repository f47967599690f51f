"""Reading input files: regular files only, up to a size cap, as text that names its file.

A FIFO would block the reader forever and a device such as /dev/zero never ends; a
multi-gigabyte file would be read whole before TOML could refuse it. Every file the
package reads on a user's word (scenarios, campaigns, their base scenarios, signing
keys) goes through `read_input`, which refuses those with one line naming the file.

`read_toml` also refuses what no scenario or campaign holds and what the readers after
it cannot report or walk: a key with a control character (a newline in a key would
split the one-line error that names it), tables or arrays nested more than MAX_DEPTH
deep (TOML's dotted keys nest without limit: ``[a.b.c....]`` of thousands of parts
parses, and every recursive walk of it then overflows Python's stack) and an integer
beyond any double (tomllib reads integers of any size up to 4300 digits; every reader
takes a number as a double or a 64-bit integer, and ``math.isfinite`` of 10^400 raises
OverflowError).

Some of that must be refused before the parser sees it (`_check_shape`): tomllib spends
time and memory quadratic in a dotted key's parts (a 60 KB key of 30,000 parts took
3.8 GB), and about 3 microseconds a value, so the text is first scanned for a dotted key of
more than MAX_DEPTH parts and for more than MAX_TOKENS values, separators and lines.
Either way no file within MAX_INPUT_BYTES takes more than a few seconds or a few hundred
MB to refuse.
"""

from __future__ import annotations

import os
import re
import stat
import sys
import tomllib
from pathlib import Path
from typing import Any

__all__ = ["MAX_DEPTH", "MAX_INPUT_BYTES", "MAX_TOKENS", "read_input", "read_toml"]

# Far above any scenario a user writes: 10^5 attackers' positions and velocities take
# about 10 MB of TOML.
MAX_INPUT_BYTES = 16 * 1024 * 1024
# Tables and arrays inside one another: the deepest key of a scenario is 4 levels down
# (herding.protected_area.potential.R_hat), a position 3 (attackers.positions[0][1]).
MAX_DEPTH = 32
# Commas, equals signs, opening brackets and braces, and lines, counted on the raw text: a
# bound on what the parser builds (10^5 attackers' positions and velocities have 6e5).
MAX_TOKENS = 1_000_000
_TOKEN_CHARACTERS = ",=[{\n"
# A dotted key: parts (bare, "quoted" or 'literal') joined by dots, matched whole and at a
# part's start only (possessive quantifiers, no backtracking), so that finding every one in
# the text takes one pass whatever the text (a string holding dots is counted too: refusing
# a 33-part dotted word in a string costs nothing real).
_PART = r"""(?:[A-Za-z0-9_-]++|"[^"\n]*+"|'[^'\n]*+')"""
_DOTTED = re.compile(rf"(?<![A-Za-z0-9_-]){_PART}(?:[ \t]*+\.[ \t]*+{_PART})++")
_PARTS = re.compile(_PART)
_LARGEST_DOUBLE = sys.float_info.max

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
    """A TOML file read by `read_input`; not UTF-8, not TOML, an integer past Python's
    digit limit, nested beyond Python's recursion limit or MAX_DEPTH, or a key that is not
    printable raises `error` naming the file."""
    data = read_input(path, error)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
    _check_shape(text, path, error)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{path}: not valid TOML: arrays or tables nested too deeply") from None
    except ValueError:  # int() of a literal past Python's digit limit (not a TOMLDecodeError)
        raise error(f"{path}: not valid TOML: an integer of more than {sys.get_int_max_str_digits()} digits") from None
    _check_tree(data, path, error)
    return data


def _check_shape(text: str, path: str | Path, error: type[Exception]) -> None:
    """What the TOML parser would spend too long or too much memory on (module docstring)."""
    tokens = sum(map(text.count, _TOKEN_CHARACTERS))
    if tokens > MAX_TOKENS:
        raise error(f"{path}: {tokens} values, separators and lines, more than the {MAX_TOKENS} an input file may have")
    for dotted in _DOTTED.finditer(text):
        if dotted.end() - dotted.start() > 2 * MAX_DEPTH and len(_PARTS.findall(dotted.group())) > MAX_DEPTH:
            line = text.count("\n", 0, dotted.start()) + 1
            raise error(f"{path}: line {line}: a dotted key of more than {MAX_DEPTH} parts (nested more than "
                        f"{MAX_DEPTH} tables deep)")


def _show(parts: tuple) -> str:
    """A key's path as the readers name it (a.b[0].c), control characters escaped, a
    long one cut short."""
    if len(parts) > 8:
        return f"{_show(parts[:4])}...({len(parts)} levels)"
    out = ""
    for part in parts:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in part)
            out += f".{text}" if out else text
    return out


def _check_tree(data: dict, path: str | Path, error: type[Exception]) -> None:
    """Every key printable, nothing nested more than MAX_DEPTH deep, every integer within
    a double's range (without recursion: the tree may be deeper than the stack)."""
    stack: list[tuple[Any, tuple]] = [(data, ())]
    while stack:
        node, parts = stack.pop()
        if len(parts) > MAX_DEPTH:
            raise error(f"{path}: {_show(parts)}: nested more than {MAX_DEPTH} tables or arrays deep")
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in items:
            if isinstance(key, str) and not key.isprintable():
                raise error(f"{path}: {_show((*parts, key))}: a key must be printable text (no control characters or line breaks)")
            if isinstance(value, (dict, list)):
                stack.append((value, (*parts, key)))
            elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > _LARGEST_DOUBLE:
                raise error(f"{path}: {_show((*parts, key))}: an integer of {len(str(abs(value)))} digits, "
                            f"beyond any double (at most {_LARGEST_DOUBLE:.4g})")
