"""The ``biped-hill`` parser: one subcommand per module of this package."""

from __future__ import annotations

import argparse

from .. import __version__
from .gait import add_gait_command
from .optimize import add_optimize_command
from .options import _common_options, _Parser
from .replay import add_replay_command
from .reproduce import add_reproduce_command
from .sweep import add_sweep_command
from .verify import add_verify_command

# the subcommands in the order of ``biped-hill --help``
COMMANDS = (
    add_gait_command,
    add_verify_command,
    add_sweep_command,
    add_reproduce_command,
    add_replay_command,
    add_optimize_command,
)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; each subcommand's ``func`` runs it and returns the exit status."""
    parser = _Parser(prog="biped-hill", description="Running gaits of a Hill-muscle-actuated 5-link planar biped.")
    parser.add_argument("--version", action="version", version=f"biped-hill {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    common = _common_options()

    def add(name, **kwargs):
        return sub.add_parser(name, parents=[common], **kwargs)

    for add_command in COMMANDS:
        add_command(add)
    return parser
