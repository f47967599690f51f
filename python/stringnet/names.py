"""Names a user types: keys of scenario and campaign files, bundled scenarios and campaigns.

Every message that rejects a name says what was probably meant (``unknown_key``), and a
required key that is missing says which given key looks like a misspelling of it
(``missing_key``).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from pathlib import Path

__all__ = ["close_matches", "unknown_key", "missing_key", "bundled_folder", "bundled_names", "not_bundled"]

PACKAGE = Path(__file__).parent


def bundled_folder(name: str) -> Path:
    """The folder of the bundled scenarios or campaigns: the installed package's copy, or
    in an editable install (which installs only the compiled module) the checkout's."""
    installed = PACKAGE / name
    return installed if installed.is_dir() else PACKAGE.parents[1] / name


def close_matches(word: str, known: Iterable[str]) -> list[str]:
    """The known names that `word` is probably a misspelling of, best first (at most 3)."""
    return difflib.get_close_matches(word, sorted(set(known)), n=3, cutoff=0.6)


def _either(names: list[str]) -> str:
    return " or ".join(names)


def unknown_key(word: str, known: Iterable[str], what: str = "unknown key") -> str:
    """`unknown key (did you mean sensing_radius? known: ...)`."""
    known = sorted(set(known))
    guess = close_matches(word, known)
    hint = f"did you mean {_either(guess)}? " if guess else ""
    return f"{what} ({hint}known: {', '.join(known)})"


def missing_key(name: str, given: Iterable[str], known: Iterable[str]) -> str:
    """`missing (required)`, and which given key that is not a known one looks like `name`."""
    strays = [key for key in given if key not in set(known)]
    look_alike = [key for key in strays if name in close_matches(key, [name])]
    if look_alike:
        return f"missing (required); {_either(look_alike)} is given: a misspelling of {name}?"
    return "missing (required)"


def bundled_names(folder: Path) -> list[str]:
    """The names (file stems) of the TOML files in a bundled folder, sorted."""
    return sorted(p.stem for p in folder.glob("*.toml"))


def not_bundled(name: str, folder: Path, kind: str) -> str:
    """`no such bundled scenario (did you mean cdc2019? bundled: cdc2019, clutter, copter)`."""
    have = bundled_names(folder)
    guess = close_matches(name, have)
    hint = f"did you mean {_either(guess)}? " if guess else ""
    return f"no such bundled {kind} ({hint}bundled: {', '.join(have)})"
