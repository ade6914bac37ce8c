"""What every ``jetsolve`` command shares: the one-line error, the progress bar, atomic writes."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from jetsolve.formats.temporary import make_temporary

__all__ = [
    "CliError",
    "ProgressBar",
    "scene_command",
    "write_atomically",
    "write_path_atomically",
]


class CliError(Exception):
    """A user-facing failure: printed as one line, exit status 2."""


class ProgressBar:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal.

    Hand-written (a dozen lines) so that jetsolve keeps to numpy and scipy.
    """

    def __init__(self, label: str, stream=None):
        self.label, self.stream = label, stream or sys.stderr
        self.enabled = self.stream.isatty()
        self.start = time.monotonic()

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(round(width * fraction))
        elapsed = time.monotonic() - self.start
        eta = elapsed / fraction - elapsed if fraction > 0 else 0.0
        self.stream.write(
            f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {100 * fraction:5.1f}% ETA "
            f"{eta:5.1f}s"
        )
        if fraction >= 1.0:
            self.stream.write("\n")
        self.stream.flush()


def write_atomically(path: Path, write) -> None:
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise CliError(f"output folder {str(directory)!r} does not exist")
    fd, tmp = make_temporary(directory, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_path_atomically(path: Path, write) -> None:
    """Like :func:`write_atomically` for writers that take a file name."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise CliError(f"output folder {str(directory)!r} does not exist")
    fd, tmp = make_temporary(directory, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def scene_command(sub, name: str, help_text: str, func) -> argparse.ArgumentParser:
    """A subcommand that takes a scene file and the solve's ``--ridge``."""
    p = sub.add_parser(name, help=help_text, description=help_text)
    p.add_argument("scene", help="scene JSON file (shared/schema/scene.schema.json)")
    p.add_argument(
        "--ridge",
        type=float,
        default=0.0,
        help="relative ridge regularisation for ill-conditioned systems (default 0)",
    )
    p.set_defaults(func=func)
    return p
