"""``jetsolve solve | sample | particles | streamlines | info``: a scene and its field.

Every command also reads a .jetz particle file (``jetsolve project -o fit.jetz``) in place
of the scene: its particles become a scene of free particles (``fit.jetz_io``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from jetsolve.cli.common import (
    CliError,
    ProgressBar,
    scene_command,
    write_atomically,
    write_path_atomically,
)
from jetsolve.cli.sequence import add_cluster_arguments, run_sample_frames
from jetsolve.export.fields import VTI_ARRAYS, export_field
from jetsolve.export.guides import write_streamlines
from jetsolve.export.sequence import export_sequence, moving_field, parse_frames, solve_scene_file
from jetsolve.field.sampling import GridSpec, probe_divergence
from jetsolve.formats.axes import PRESETS, get_preset
from jetsolve.formats.particles import particle_table, write_particles_csv, write_particles_json
from jetsolve.formats.registry import FORMATS, GRID_FORMATS, format_for_path, get_format
from jetsolve.trace.scene_lines import PreviewSettings

__all__ = [
    "PRESET_NAMES",
    "PROBE_RESOLUTION",
    "add_scene_commands",
    "cmd_info",
    "cmd_particles",
    "cmd_sample",
    "cmd_solve",
    "cmd_streamlines",
]

PROBE_RESOLUTION = {2: (48, 48), 3: (20, 20, 20)}
PRESET_NAMES = tuple(PRESETS)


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
    solution = solve_scene_file(args.scene, args.ridge)
    _print_report(solution)
    text = json.dumps(solution.to_document(), indent=2).encode()
    write_atomically(Path(args.output), lambda fh: fh.write(text))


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


def _sample_frames(args, spec) -> None:
    """``sample --frames``: one file per frame, of a scene (its keyframes, or the still field)
    or of a simulated trajectory; on a Dask cluster with ``--scheduler`` or ``--workers``."""
    frames = parse_frames(args.frames)
    if Path(args.scene).suffix.lower() == ".npz" and args.bounds is None:
        raise CliError("--bounds is needed to sample a trajectory (it holds no box)")
    moving = moving_field(args.scene, args.ridge)
    grid = _grid_from_args(args, moving)  # a MovingField has the dim and box it reads
    options = {
        "format": spec.name,
        "preset": args.preset,
        "normalize": args.normalize,
        "vti_arrays": tuple(args.vti_arrays or ()),
        "vti_encoding": args.vti_encoding,
    }
    if args.scheduler is not None or args.workers is not None:
        run_sample_frames(args, moving, grid, frames, options)
        return
    report = export_sequence(
        moving.timeline,
        grid,
        args.output,
        frames,
        args.fps,
        a=moving.a,
        progress=ProgressBar("frames"),
        **options,
    )
    print(
        f"wrote {report.frames} frames at {report.fps:g} fps: {report.files[0]} .. "
        f"{report.files[-1]}"
    )
    if args.report:
        text = json.dumps(report.to_dict(), indent=2).encode()
        write_atomically(Path(args.report), lambda fh: fh.write(text))


def cmd_sample(args) -> None:
    out = Path(args.output)
    spec = get_format(args.format) if args.format else _output_format(out, "grid")
    available, reason = spec.status()
    if not available:
        raise CliError(f"{spec.label} is unavailable: {reason}")
    if args.frames is not None:
        _sample_frames(args, spec)
        return
    given = [f"--{n}" for n in ("scheduler", "workers") if getattr(args, n) is not None]
    if given:
        raise CliError(f"{' and '.join(given)} run a frame sequence: give --frames FIRST-LAST")
    solution = solve_scene_file(args.scene, args.ridge)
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
        write_atomically(Path(args.report), lambda fh: fh.write(text))


def cmd_particles(args) -> None:
    out = Path(args.output)
    spec = _output_format(out, "particles")
    solution = solve_scene_file(args.scene, args.ridge)
    table = particle_table(solution.field, get_preset(args.preset))
    writer = write_particles_csv if spec.name == "csv" else write_particles_json
    write_path_atomically(out, lambda p: writer(p, table))
    _print_report(solution)
    print(f"wrote {out} ({len(table.sigma)} particles, preset {args.preset})")


def cmd_streamlines(args) -> None:
    out = Path(args.output)
    spec = _output_format(out, "lines")
    try:
        PreviewSettings(max_lines=args.max_lines, seed=args.seed)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    solution = solve_scene_file(args.scene, args.ridge)
    report = {}

    def write(p):
        report.update(
            write_streamlines(
                solution, p, spec.name, args.preset, max_lines=args.max_lines, seed=args.seed
            )
        )

    write_path_atomically(out, write)
    _print_report(solution)
    print(f"wrote {out} ({report['lines']} lines, {report['points']} points, preset {args.preset})")


def cmd_info(args) -> None:
    solution = solve_scene_file(args.scene, args.ridge)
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


def add_scene_commands(sub) -> None:
    """Register the scene commands on the ``jetsolve`` subparsers."""

    p = scene_command(
        sub,
        "solve",
        "solve every constraint and write the solved scene (all particles free)",
        cmd_solve,
    )
    p.add_argument("-o", "--output", required=True, help="solved scene JSON to write")
    presets = sorted(PRESET_NAMES)
    p = scene_command(
        sub,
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
        "--frames",
        metavar="FIRST-LAST",
        help="write a sequence, one file per frame (-o with a run of #, e.g. out_####.vdb: "
        "out_0001.vdb ...); SCENE may then be a trajectory NPZ of jetsolve simulate (with "
        "--bounds). With --scheduler or --workers the frames run on a Dask cluster, each with a "
        "sidecar, the run's report in out_report.json, and a rerun skips the frames up to date; "
        "without them in this process (a cluster's start-up outweighs most sequences on one "
        "machine). The server's single NPZ with a time axis is one local write",
    )
    p.add_argument(
        "--fps", type=float, default=24.0, help="frames per second of --frames (default 24)"
    )
    add_cluster_arguments(p, chain=False, default="the frames in this process, no cluster")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="output file: .npz, .fga (Unreal), .vf (Unity), .vdb (OpenVDB), .vti (VTK)",
    )
    p = scene_command(sub, "particles", "write the solved particles as a point list", cmd_particles)
    p.add_argument("--preset", choices=presets, default="identity", help="host axes (3D scenes)")
    p.add_argument("-o", "--output", required=True, help="output file: .csv or .json")
    p = scene_command(
        sub, "streamlines", "trace streamlines and write them as polylines", cmd_streamlines
    )
    p.add_argument("--max-lines", type=int, default=200, help="most lines to trace (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the line placement")
    p.add_argument(
        "--preset", choices=presets, default="identity", help="host axes (2D lines get z = 0)"
    )
    p.add_argument("-o", "--output", required=True, help="output file: .obj (l records) or .ply")
    p = scene_command(
        sub, "info", "counts, bounds, solve report and max |div u| on a probe grid", cmd_info
    )
    p.add_argument("--json", action="store_true", help="print the information as JSON")
