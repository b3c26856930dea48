"""The ``biped-hill`` parser: one subcommand per module of this package.

Each command module names its subcommand (``NAME``, ``HELP``, ``DESCRIPTION``) and adds its
options with ``add_options(p)``, which also sets ``func``: the function that runs it and
returns the exit status.
"""

from __future__ import annotations

import argparse

from .. import __version__
from . import gait, optimize, replay, reproduce, sweep, verify
from .options import _common_options, _Parser

COMMANDS = (gait, verify, sweep, reproduce, replay, optimize)  # in the order of ``biped-hill --help``


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; each subcommand's ``func`` runs it and returns the exit status."""
    parser = _Parser(prog="biped-hill", description="Running gaits of a Hill-muscle-actuated 5-link planar biped.")
    parser.add_argument("--version", action="version", version=f"biped-hill {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    common = _common_options()
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, parents=[common], help=command.HELP, description=command.DESCRIPTION)
        command.add_options(p)
    return parser
