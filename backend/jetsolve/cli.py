"""The ``jetsolve`` command line: solve, sample, export and inspect scenes.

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

from jetsolve.errors import Cancelled, SceneError
from jetsolve.export.fields import VTI_ARRAYS, export_field
from jetsolve.export.guides import write_streamlines
from jetsolve.field.sampling import GridSpec, probe_divergence
from jetsolve.formats.axes import PRESETS, get_preset
from jetsolve.formats.particles import particle_table, write_particles_csv, write_particles_json
from jetsolve.formats.registry import FORMATS, GRID_FORMATS, format_for_path, get_format
from jetsolve.formats.vdb import VdbUnavailable
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene
from jetsolve.trace.scene_lines import PreviewSettings

__all__ = [
    "PROBE_RESOLUTION",
    "PRESET_NAMES",
    "CliError",
    "ProgressBar",
    "cmd_solve",
    "cmd_sample",
    "cmd_particles",
    "cmd_streamlines",
    "cmd_info",
    "cmd_project",
    "build_parser",
    "main",
]

PROBE_RESOLUTION = {2: (48, 48), 3: (20, 20, 20)}
PRESET_NAMES = tuple(PRESETS)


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


def _write_path_atomically(path: Path, write) -> None:
    """Like :func:`_write_atomically` for writers that take a file name."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise CliError(f"output folder {str(directory)!r} does not exist")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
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
        print(
            f"removed trace {item['trace']:.4g} from the target gradient of {item['source']}",
            file=stream,
        )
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
        raise CliError(
            f"--bounds needs {2 * d} numbers (min then max) for a {d}D scene, got "
            f"{len(args.bounds)}"
        )
    else:
        lo, hi = args.bounds[:d], args.bounds[d:]
    try:
        return GridSpec(args.res, lo, hi)
    except ValueError as exc:
        raise CliError(str(exc)) from None


def _output_format(out: Path, kind: str):
    """The format of an output file by extension, restricted to one kind."""
    try:
        return format_for_path(out, kind=kind)
    except ValueError:
        known = ", ".join(sorted(f.extension for f in FORMATS.values() if f.kind == kind))
        raise CliError(
            f"unsupported output format {out.suffix or '(none)'!r} for {str(out)!r}: use {known}"
        ) from None


def _print_export(report, stream=None) -> None:
    stream = stream or sys.stdout
    res = "x".join(map(str, report.resolution))
    print(
        f"wrote {report.path} ({report.format}, {res}, preset {report.preset}, {report.bytes} "
        "bytes)",
        file=stream,
    )
    if report.normalized:
        print(
            f"normalised: velocities scaled by {report.normalization_scale:.6g} (max |u| was "
            f"{report.max_speed:.6g})",
            file=stream,
        )
    analytic = (
        "n/a" if report.analytic_max_abs_div is None else f"{report.analytic_max_abs_div:.2e}"
    )
    print(
        f"max |div u|: {report.fd_max_abs_div:.3e} by finite differences on the grid (mean "
        f"{report.fd_mean_abs_div:.3e}), "
        f"{analytic} analytic at {report.analytic_probe_points} grid points",
        file=stream,
    )
    for note in report.notes:
        print(f"note: {note}", file=stream)
    for w in report.warnings:
        print(f"warning: {w}", file=stream)


def cmd_sample(args) -> None:
    out = Path(args.output)
    spec = get_format(args.format) if args.format else _output_format(out, "grid")
    available, reason = spec.status()
    if not available:
        raise CliError(f"{spec.label} is unavailable: {reason}")
    solution = _solve(args.scene, args.ridge)
    grid = _grid_from_args(args, solution.scene)
    report = export_field(
        solution.field,
        grid,
        out,
        format=spec.name,
        preset=args.preset,
        normalize=args.normalize,
        vti_arrays=tuple(args.vti_arrays or ()),
        vti_encoding=args.vti_encoding,
        progress=ProgressBar("sampling"),
    )
    _print_report(solution)
    _print_export(report)
    if args.report:
        text = json.dumps(report.to_dict(), indent=2).encode()
        _write_atomically(Path(args.report), lambda fh: fh.write(text))


def cmd_particles(args) -> None:
    out = Path(args.output)
    spec = _output_format(out, "particles")
    solution = _solve(args.scene, args.ridge)
    table = particle_table(solution.field, get_preset(args.preset))
    writer = write_particles_csv if spec.name == "csv" else write_particles_json
    _write_path_atomically(out, lambda p: writer(p, table))
    _print_report(solution)
    print(f"wrote {out} ({len(table.sigma)} particles, preset {args.preset})")


def cmd_streamlines(args) -> None:
    out = Path(args.output)
    spec = _output_format(out, "lines")
    try:
        PreviewSettings(max_lines=args.max_lines, seed=args.seed)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    solution = _solve(args.scene, args.ridge)
    report = {}

    def write(p):
        report.update(
            write_streamlines(
                solution, p, spec.name, args.preset, max_lines=args.max_lines, seed=args.seed
            )
        )

    _write_path_atomically(out, write)
    _print_report(solution)
    print(f"wrote {out} ({report['lines']} lines, {report['points']} points, preset {args.preset})")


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
        "max_speed": float(
            np.linalg.norm(solution.field.velocity(grid.points()), axis=1).max(initial=0.0)
        ),
        **solution.report(),
    }
    if args.json:
        print(json.dumps(info, indent=2))
        return
    print(
        f"{scene.dim}D scene, kernel a = {scene.kernel_a}, bounds {info['bounds']['min']} .. "
        f"{info['bounds']['max']}"
    )
    _print_report(solution)
    print(
        f"elements: {info['elements']}; on a {info['probe']} probe grid: max |div u| = "
        f"{info['max_abs_div']:.2e}, max |u| = {info['max_speed']:.3g}"
    )


def cmd_project(args) -> None:
    from jetsolve.field.grid_field import GridField
    from jetsolve.fit.projection import project
    from jetsolve.fit.projection_options import ProjectionOptions
    from jetsolve.formats.registry import read_field

    imported = read_field(args.field)
    data = GridField(imported.velocity, imported.bounds_min, imported.bounds_max)
    spacing = args.spacing
    if args.spacing_voxels is not None:
        spacing = args.spacing_voxels * float(data.grid.spacing.mean())
    sigma = None if args.sigma == "auto" else _positive_float("--sigma", args.sigma)
    options = ProjectionOptions(
        layout=args.layout,
        spacing=spacing,
        particles=args.particles,
        sigma=sigma,
        order=args.order,
        ridge=args.ridge,
        seed=args.seed,
        method=args.method,
        **({"maxiter": args.max_iterations} if args.max_iterations is not None else {}),
    )
    warm = None
    if args.warm_start is not None:
        try:
            warm = read_scene_file(args.warm_start)
        except SceneError as exc:
            raise CliError(f"--warm-start {args.warm_start}: {exc}") from None
    try:
        result = project(data, options, progress=ProgressBar("projecting"), warm_start=warm)
    except SceneError as exc:
        raise CliError(f"--warm-start {args.warm_start}: {exc}") from None
    doc = result.scene_document(data.grid.bounds_min, data.grid.bounds_max)
    text = json.dumps(doc, indent=1).encode()
    report = dict(
        result.report, input=str(args.field), sweep=[row.__dict__ for row in result.sweep]
    )
    _write_atomically(Path(args.output), lambda fh: fh.write(text))
    if args.report:
        _write_atomically(
            Path(args.report), lambda fh: fh.write(json.dumps(report, indent=2).encode())
        )
    r = result.report
    print(
        f"{r['particles']} particles (sigma {r['sigma']:.4g}, {r['layout']}): relative L2 error "
        f"{r['relativeL2']:.3e}, "
        f"compression {r['compressionRatio']:.1f}:1; downsampled baseline at equal storage "
        f"{r['baseline']['relativeL2']:.3e}"
    )
    warm_note = ", from the warm start" if r.get("warmStart", {}).get("used") else ""
    print(f"solver: {r['method']}, {r['iterations']} iterations{warm_note}")
    print(
        f"divergence: input (finite differences) max {r['divergence']['inputFdMax']:.3g}; "
        f"output analytic max {r['divergence']['outputAnalyticMax']:.1e}, finite differences max "
        f"{r['divergence']['outputFdMax']:.3g}"
    )


def _positive_float(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise CliError(f"{name} must be a number or 'auto', got {text!r}") from None
    if not value > 0:
        raise CliError(f"{name} must be > 0, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jetsolve",
        description="Solve, sample and inspect Jetfield scenes (jet-particle vector fields).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name, help_text, func):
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

    p = add(
        "solve", "solve every constraint and write the solved scene (all particles free)", cmd_solve
    )
    p.add_argument("-o", "--output", required=True, help="solved scene JSON to write")
    presets = sorted(PRESET_NAMES)
    p = add(
        "sample",
        "solve if needed, then sample the velocity on a cell-centred grid and export it",
        cmd_sample,
    )
    p.add_argument(
        "--res",
        type=int,
        nargs="+",
        required=True,
        metavar="N",
        help="samples per axis: NX NY [NZ]",
    )
    p.add_argument(
        "--bounds",
        type=float,
        nargs="+",
        metavar="X",
        help="X0 Y0 [Z0] X1 Y1 [Z1] (default: the scene's bounds)",
    )
    p.add_argument(
        "--preset",
        choices=presets,
        default="identity",
        help="host axes: unreal, unity, houdini, blender (default: ours unchanged)",
    )
    p.add_argument(
        "--normalize",
        action="store_true",
        help="scale the field so that max |u| = 1 (the scale is printed)",
    )
    p.add_argument(
        "--format", choices=GRID_FORMATS, help="file format (default: from the extension)"
    )
    p.add_argument(
        "--vti-arrays",
        nargs="*",
        choices=VTI_ARRAYS,
        metavar="NAME",
        help="extra VTI point arrays: speed vorticity divergence",
    )
    p.add_argument(
        "--vti-encoding",
        choices=("binary", "appended"),
        default="binary",
        help="VTI data: inline base64 or appended raw",
    )
    p.add_argument("--report", metavar="FILE", help="also write the export report as JSON")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="output file: .npz, .fga (Unreal), .vf (Unity), .vdb (OpenVDB), .vti (VTK)",
    )
    p = add("particles", "write the solved particles as a point list", cmd_particles)
    p.add_argument("--preset", choices=presets, default="identity", help="host axes (3D scenes)")
    p.add_argument("-o", "--output", required=True, help="output file: .csv or .json")
    p = add("streamlines", "trace streamlines and write them as polylines", cmd_streamlines)
    p.add_argument("--max-lines", type=int, default=200, help="most lines to trace (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the line placement")
    p.add_argument(
        "--preset", choices=presets, default="identity", help="host axes (2D lines get z = 0)"
    )
    p.add_argument("-o", "--output", required=True, help="output file: .obj (l records) or .ply")
    p = add("info", "counts, bounds, solve report and max |div u| on a probe grid", cmd_info)
    p.add_argument("--json", action="store_true", help="print the information as JSON")
    p = sub.add_parser(
        "project",
        help="fit free jet particles to a sampled velocity field (compression)",
        description="fit free jet particles to a sampled velocity field (compression)",
    )
    p.add_argument("field", help="sampled field: .npz, .vti, .vdb, .fga or .vf")
    p.add_argument(
        "--layout",
        choices=("grid", "poisson", "adaptive"),
        default="grid",
        help="particle layout (default grid)",
    )
    p.add_argument("--spacing", type=float, help="particle spacing in world units")
    p.add_argument("--spacing-voxels", type=float, help="particle spacing in voxels of the input")
    p.add_argument("--particles", type=int, help="particle count (default: one per 4^d voxels)")
    p.add_argument(
        "--sigma",
        default="auto",
        help="kernel size in world units, or auto (held-out samples; default)",
    )
    p.add_argument("--order", type=int, choices=(0, 1), default=0, help="0-jets or 1-jets")
    p.add_argument(
        "--ridge", type=float, default=1e-8, help="relative ridge regularisation (default 1e-8)"
    )
    p.add_argument(
        "--seed", type=int, default=0, help="seed of the Poisson layout and the held-out split"
    )
    p.add_argument(
        "--method",
        choices=("auto", "sparse", "matrix-free"),
        default="auto",
        help=(
            "least-squares solver: sparse design matrix, matrix-free CGLS (numba), "
            "or auto by size (default)"
        ),
    )
    p.add_argument(
        "--max-iterations", type=int, help="iteration limit of the matrix-free solver (default 500)"
    )
    p.add_argument(
        "--warm-start",
        metavar="SCENE",
        help="a previous fitted scene (same layout, order, sigma): "
        "the solver starts from its particles; with --sigma auto its sigma is reused",
    )
    p.add_argument("--report", metavar="FILE", help="write the report as JSON")
    p.add_argument("-o", "--output", required=True, help="scene JSON to write (free particles)")
    p.set_defaults(func=cmd_project)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
