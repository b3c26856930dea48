"""The ``biped-hill`` parser: one subcommand per module of this package.

Each command module names its subcommand (``NAME``, ``HELP``, ``DESCRIPTION``) and adds its
options with ``add_options(p)``, which also sets ``func``: the function that runs it and
returns the exit status. :func:`parse_args` parses a command line once for every command: the
options given (``args.given``, for ``--resume``'s checks), a "did you mean" for a misspelt option,
command or choice, and a warning for an angle in degrees that looks like radians.
"""

from __future__ import annotations

import argparse
import difflib
import math
import re

from .. import __version__
from . import compare, gait, optimize, replay, reproduce, sweep, verify
from .options import _common_options, _Parser

_COMMANDS = (gait, verify, sweep, reproduce, replay, optimize, compare)  # in the order of ``biped-hill --help``


class _CommandParser(_Parser):
    """The commands' parser: its usage errors also suggest the nearest option, command or choice."""

    def error(self, message):
        super().error(message + _invalid_choice_hint(message))


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; each subcommand's ``func`` runs it and returns the exit status."""
    parser = _CommandParser(
        prog="biped-hill", description="Running gaits of a Hill-muscle-actuated 5-link planar biped."
    )
    parser.add_argument("--version", action="version", version=f"biped-hill {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_CommandParser, metavar="COMMAND")
    common = _common_options()
    for command in _COMMANDS:
        p = sub.add_parser(command.NAME, parents=[common], help=command.HELP, description=command.DESCRIPTION)
        command.add_options(p)
    return parser


def _subcommands(parser: argparse.ArgumentParser) -> dict:
    """The subcommands' parsers by name."""
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def _nearest(word: str, candidates) -> str | None:
    """The candidate nearest to a misspelt ``word`` (difflib's ratio of at least 0.6), or None."""
    close = difflib.get_close_matches(word, list(candidates), n=1)
    return close[0] if close else None


def _invalid_choice_hint(message: str) -> str:
    """``; did you mean 'x'?`` for argparse's "invalid choice: 'y' (choose from ...)", else ""."""
    match = re.search(r"invalid choice: '(.*?)' \(choose from (.*)\)$", message)
    if match is None:
        return ""
    choices = [c.strip().strip("'") for c in match.group(2).split(",")]
    near = _nearest(match.group(1), choices)
    return f"; did you mean '{near}'?" if near else ""


def _unknown_options_hint(parsers, unknown: list[str]) -> str:
    """``; did you mean --x?`` for each unrecognized option that is near one of ``parsers``'."""
    options = {s for p in parsers for a in p._actions for s in a.option_strings if s.startswith("--")}
    flags = [word.split("=", 1)[0] for word in unknown if word.startswith("--")]
    near = {flag: _nearest(flag, options) for flag in flags}
    hints = [f"{n} for {flag}" if len(flags) > 1 else n for flag, n in near.items() if n]
    return f"; did you mean {', '.join(hints)}?" if hints else ""


_UNSET = object()


def given_options(parser: argparse.ArgumentParser, argv: list[str], command: str) -> set:
    """The destinations of ``command``'s options given in the command line ``argv`` (not left at
    their default): ``argv`` parsed again with every default of the command unset (and then the
    defaults put back)."""
    sub = _subcommands(parser)[command]
    actions = [a for a in sub._actions if a.dest != "help"]
    defaults = [a.default for a in actions]
    try:
        for action in actions:
            action.default = _UNSET
        again, _ = parser.parse_known_args(argv)
    finally:
        for action, default in zip(actions, defaults, strict=True):
            action.default = default
    dests = {a.dest for a in actions}
    return {k for k, v in vars(again).items() if v is not _UNSET and k in dests}


def _radians_warnings(sub: argparse.ArgumentParser, args, given: set) -> list[str]:
    """One line for each given angle in degrees (an option of metavar DEG) whose value is nonzero
    and below 2 pi in magnitude: it looks like radians."""
    lines = []
    for action in sub._actions:
        if action.metavar != "DEG" or action.dest not in given:
            continue
        value = getattr(args, action.dest)
        values = value if isinstance(value, list) else [value]
        flat = [v for chunk in values for v in (chunk if isinstance(chunk, list) else [chunk])]
        small = [v for v in flat if isinstance(v, float) and v != 0 and abs(v) < 2 * math.pi]
        if small:
            shown = " ".join(f"{v:g}" for v in small)
            as_deg = " ".join(f"{math.degrees(v):.4g}" for v in small)
            lines.append(
                f"biped-hill: warning: {action.option_strings[0]} {shown} looks like radians: the option takes "
                f"degrees (as radians it would be {as_deg} deg)"
            )
    return lines


def parse_args(argv: list[str], parser: argparse.ArgumentParser | None = None) -> argparse.Namespace:
    """Parse a command line with ``parser`` (default: :func:`build_parser`'s): the options,
    ``args.given``, the destinations given in ``argv``, and ``args.warnings``, one line for each
    given angle in degrees that looks like radians (nonzero and below 2 pi in magnitude).

    A usage error exits 2 with one line, which names the nearest option, command or choice to a
    misspelt one ("did you mean").
    """
    parser = parser or build_parser()
    args, unknown = parser.parse_known_args(argv)
    sub = _subcommands(parser)[args.command]
    if unknown:  # the command's own parser reports it, with the nearest of its options
        sub.error(f"unrecognized arguments: {' '.join(unknown)}" + _unknown_options_hint([sub, parser], unknown))
    args.given = given_options(parser, argv, args.command)
    args.warnings = _radians_warnings(sub, args, args.given)
    return args
