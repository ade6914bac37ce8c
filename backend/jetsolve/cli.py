"""The ``jetsolve`` command line: solve, sample and inspect scenes.

Every failure ends with one line ``jetsolve: error: <cause>`` and exit status 2
(1 for an interrupted run); nothing is written to ``-o`` unless the command
succeeded (outputs are written to a temporary file and renamed).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .errors import SceneError
from .pipeline import solve_scene
from .sampling import GridSpec, probe_divergence, sample_velocity
from .scene import read_scene_file

PROBE_RESOLUTION = {2: (48, 48), 3: (20, 20, 20)}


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
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {100 * fraction:5.1f}% ETA {eta:5.1f}s")
        if fraction >= 1.0:
            self.stream.write("\n")
        self.stream.flush()


def _write_atomically(path: Path, write) -> None:
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise CliError(f"output folder {str(directory)!r} does not exist")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _solve(path: str, ridge: float):
    return solve_scene(read_scene_file(path), ridge=ridge)


def _print_report(solution, stream=None) -> None:
    stream = stream or sys.stdout
    r = solution.report()
    line = f"particles: {r['particles']} ({r['constrained']} constrained, {r['free']} free)"
    if "residual" in r:
        line += f"; residual {r['residual']:.2e}; condition {r['condition']:.2e} ({r['method']})"
    print(line, file=stream)
    for item in r.get("removedTrace", []):
        print(f"removed trace {item['trace']:.4g} from the target gradient of {item['source']}", file=stream)
    for w in r["warnings"]:
        print(f"warning: {w}", file=stream)


def cmd_solve(args) -> None:
    solution = _solve(args.scene, args.ridge)
    _print_report(solution)
    text = json.dumps(solution.to_document(), indent=2).encode()
    _write_atomically(Path(args.output), lambda fh: fh.write(text))


def _grid_from_args(args, scene) -> GridSpec:
    d = scene.dim
    if len(args.res) != d:
        raise CliError(f"--res needs {d} numbers for a {d}D scene, got {len(args.res)}")
    if args.bounds is None:
        lo, hi = scene.bounds_min, scene.bounds_max
    elif len(args.bounds) != 2 * d:
        raise CliError(f"--bounds needs {2 * d} numbers (min then max) for a {d}D scene, got {len(args.bounds)}")
    else:
        lo, hi = args.bounds[:d], args.bounds[d:]
    try:
        return GridSpec(args.res, lo, hi)
    except ValueError as exc:
        raise CliError(str(exc)) from None


def cmd_sample(args) -> None:
    out = Path(args.output)
    if out.suffix.lower() != ".npz":
        raise CliError(f"unsupported output format {out.suffix or '(none)'!r} for {str(out)!r}: use .npz")
    solution = _solve(args.scene, args.ridge)
    grid = _grid_from_args(args, solution.scene)
    velocity = sample_velocity(solution.field, grid, progress=ProgressBar("sampling"))

    def write(fh):
        np.savez(
            fh,
            velocity=velocity,
            bounds_min=grid.bounds_min,
            bounds_max=grid.bounds_max,
            sampling=np.array("cell"),
            format_version=np.array(1),
        )

    _write_atomically(out, write)
    _print_report(solution)
    print(f"wrote {out} ({'x'.join(map(str, grid.resolution))}, {velocity.nbytes / 1e6:.1f} MB of float32)")


def cmd_info(args) -> None:
    solution = _solve(args.scene, args.ridge)
    scene = solution.scene
    grid = GridSpec(PROBE_RESOLUTION[scene.dim], scene.bounds_min, scene.bounds_max)
    info = {
        "dim": scene.dim,
        "kernel_a": scene.kernel_a,
        "bounds": {"min": scene.bounds_min.tolist(), "max": scene.bounds_max.tolist()},
        "elements": len(scene.elements),
        "probe": "x".join(map(str, grid.resolution)),
        "max_abs_div": probe_divergence(solution.field, grid),
        "max_speed": float(np.linalg.norm(solution.field.velocity(grid.points()), axis=1).max(initial=0.0)),
        **solution.report(),
    }
    if args.json:
        print(json.dumps(info, indent=2))
        return
    print(f"{scene.dim}D scene, kernel a = {scene.kernel_a}, bounds {info['bounds']['min']} .. {info['bounds']['max']}")
    _print_report(solution)
    print(f"elements: {info['elements']}; on a {info['probe']} probe grid: max |div u| = {info['max_abs_div']:.2e}, max |u| = {info['max_speed']:.3g}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jetsolve", description="Solve, sample and inspect Jetfield scenes (jet-particle vector fields).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name, help_text, func):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("scene", help="scene JSON file (shared/schema/scene.schema.json)")
        p.add_argument("--ridge", type=float, default=0.0, help="relative ridge regularisation for ill-conditioned systems (default 0)")
        p.set_defaults(func=func)
        return p

    p = add("solve", "solve every constraint and write the solved scene (all particles free)", cmd_solve)
    p.add_argument("-o", "--output", required=True, help="solved scene JSON to write")
    p = add("sample", "solve if needed, then sample the velocity on a cell-centred grid", cmd_sample)
    p.add_argument("--res", type=int, nargs="+", required=True, metavar="N", help="samples per axis: NX NY [NZ]")
    p.add_argument("--bounds", type=float, nargs="+", metavar="X", help="X0 Y0 [Z0] X1 Y1 [Z1] (default: the scene's bounds)")
    p.add_argument("-o", "--output", required=True, help="output file (.npz)")
    p = add("info", "counts, bounds, solve report and max |div u| on a probe grid", cmd_info)
    p.add_argument("--json", action="store_true", help="print the information as JSON")
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except (SceneError, CliError, ValueError, OSError) as exc:
        print(f"jetsolve: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("jetsolve: interrupted; nothing was written", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
