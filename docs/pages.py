"""The reference pages generated from the code when the docs are built (docs/conf.py):
the scenario keys from the core's parameter structs (``stringnet.scenario_keys``) and the
command line from its argparse parser. They are written to docs/_generated/, which the
committed pages include, so that neither can drift from the code."""

from __future__ import annotations

import argparse
from pathlib import Path

from stringnet.cli import _parser
from stringnet.scenario_keys import GEOMETRY, scenario_keys

GENERATED = Path(__file__).parent / "_generated"


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def _value(value) -> str:
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    return f"`{value:g}`" if isinstance(value, float) else f"`{value}`"


def scenario_keys_markdown() -> str:
    """One table per section: every key a scenario file may set, its default (required,
    derived, or the value), its unit and its meaning."""
    worded = {(f"{t}.{n}" if t else n): default for t, n, default, *_ in GEOMETRY if default is not None}
    sections: dict[str, list] = {}
    for entry in scenario_keys():
        sections.setdefault(entry.key.split(".")[0] if "." in entry.key else "", []).append(entry)
    lines = []
    for section, entries in sections.items():
        title = f"`[{section}]`" if section else "Top level"
        lines += [f"## {title}", "", "| key | default | unit | meaning |", "|---|---|---|---|"]
        for e in entries:
            if e.required:
                default = "**required**"
            elif e.key in worded:
                default = worded[e.key]
            else:
                default = "derived" if e.default is None else _value(e.default)
            lines.append(f"| `{e.key}` | {default} | {_escape(e.unit)} | {_escape(e.meaning)} |")
        lines.append("")
    return "\n".join(lines)


def _arguments(parser: argparse.ArgumentParser) -> list[str]:
    rows = []
    for action in parser._actions:
        if action.help == argparse.SUPPRESS or isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        name = ", ".join(f"`{s}`" for s in action.option_strings) or f"`{action.dest.upper()}`"
        if action.choices is not None and not isinstance(action, argparse._SubParsersAction):
            name += " " + "|".join(f"`{c}`" for c in action.choices)
        elif action.option_strings and action.nargs != 0:
            name += f" `{action.metavar or action.dest.upper()}`"
        default = action.default
        shown = "" if default in (None, False, argparse.SUPPRESS) or not action.option_strings else f"`{default}`"
        rows.append(f"| {_escape(name)} | {_escape(shown)} | {_escape(action.help or '')} |")
    return rows


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + "."


def cli_markdown() -> str:
    """Every command of `stringnet`: its usage, what it does and each option with its default."""
    parser = _parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {choice.dest: choice.help for choice in commands._choices_actions}
    lines = []
    for name, sub in commands.choices.items():
        usage = " ".join(sub.format_usage().split())[len("usage: "):]
        lines += [f"## `stringnet {name}`", "", _sentence(helps.get(name, "")), "", "```text", usage, "```", ""]
        rows = _arguments(sub)
        if rows:
            lines += ["| argument | default | meaning |", "|---|---|---|", *rows, ""]
    return "\n".join(lines)


def write_generated() -> list[Path]:
    """Write the generated pages; return their paths."""
    GENERATED.mkdir(exist_ok=True)
    pages = {"scenario_keys.md": scenario_keys_markdown(), "cli.md": cli_markdown()}
    for name, text in pages.items():
        (GENERATED / name).write_text(text)
    return [GENERATED / name for name in pages]
