"""The ``jetsolve`` command line: solve, sample, export, inspect, project, deform, simulate.

Every failure ends with one line ``jetsolve: error: <cause>`` and exit status 2
(1 for an interrupted run); nothing is written to ``-o`` unless the command
succeeded (outputs are written to a temporary file and renamed). One module per group of
commands registers its subcommands here.
"""

from __future__ import annotations

import argparse
import sys

from jetsolve.cli.common import CliError
from jetsolve.cli.motion import add_motion_commands
from jetsolve.cli.project import add_project_command
from jetsolve.cli.scene_commands import add_scene_commands
from jetsolve.errors import Cancelled, SceneError
from jetsolve.formats.vdb import VdbUnavailable

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jetsolve",
        description="Solve, sample and inspect Jetfield scenes (jet-particle vector fields).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_scene_commands(sub)
    add_project_command(sub)
    add_motion_commands(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except (SceneError, CliError, ValueError, OSError, VdbUnavailable) as exc:
        print(f"jetsolve: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Cancelled):
        print("jetsolve: interrupted; nothing was written", file=sys.stderr)
        return 1
    return 0
