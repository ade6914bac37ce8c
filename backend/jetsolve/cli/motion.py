"""``jetsolve deform`` and ``jetsolve simulate``: a designed flow applied to frames, point sets
and the particles themselves."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from jetsolve.cli.common import CliError, ProgressBar, scene_command, write_path_atomically
from jetsolve.cli.sequence import add_cluster_arguments, run_deform_frames, wants_sequence
from jetsolve.deform.flow import SteadyField
from jetsolve.deform.frame import deform_frame
from jetsolve.deform.points import move_vertices
from jetsolve.dynamics.simulate import simulate, state_from_field, write_trajectory
from jetsolve.formats.frame_files import FRAME_FORMATS, read_frame, write_frame
from jetsolve.formats.points import POINT_FORMATS, read_points, write_points
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene

__all__ = ["add_motion_commands", "cmd_deform", "cmd_simulate"]


def _solved_field(args):
    return solve_scene(read_scene_file(args.scene), ridge=args.ridge).field


def _deform_points(args, field, src: Path, out: Path) -> None:
    points = read_points(src)
    points.positions, points.normals = move_vertices(
        field,
        points.positions,
        points.normals,
        args.time,
        args.steps,
        progress=ProgressBar("deforming"),
    )
    write_path_atomically(out, lambda path: write_points(path, points))
    print(f"moved {len(points.positions)} vertices by the flow over t = {args.time:g}")


def _deform_frame(args, field, src: Path, out: Path) -> None:
    frame = read_frame(src)
    if frame.dim != field.dim:
        raise CliError(f"the scene is {field.dim}D but {src} is a {frame.dim}D frame")
    edited, report = deform_frame(
        field,
        frame,
        args.time,
        args.steps,
        method=getattr(args, "method", "grid"),
        progress=ProgressBar("deforming"),
    )
    write_path_atomically(out, lambda path: write_frame(path, edited))
    print(
        f"det Q in [{report.det_min:.6f}, {report.det_max:.6f}]; "
        f"largest displacement {report.max_displacement:.4g}"
    )
    for name, mass in report.mass.items():
        print(
            f"{name}: mass {mass['before']:.6g} -> {mass['after']:.6g} "
            f"({100 * mass['relativeChange']:+.3f} %)"
        )
    if report.divergence is not None:
        before, after = report.divergence["before"], report.divergence["after"]
        print(
            f"velocity: max |div u| by finite differences {before['max']:.3g} -> "
            f"{after['max']:.3g} (mean {before['mean']:.3g} -> {after['mean']:.3g})"
        )
    if args.report:
        write_path_atomically(
            Path(args.report),
            lambda path: Path(path).write_text(json.dumps(report.to_dict(), indent=1) + "\n"),
        )


def cmd_deform(args) -> None:
    if wants_sequence(args, "input"):
        run_deform_frames(args)
        return
    given = [o for o in ("scheduler", "workers", "chain") if getattr(args, o, None) is not None]
    if given:
        raise CliError(f"--{given[0]} runs a frame sequence: give several frames, or -o a folder")
    args.input = args.input[0]
    src, out = Path(args.input), Path(args.output)
    suffix = src.suffix.lower()
    if out.suffix.lower() != suffix:
        raise CliError(f"the output must have the input's format ({suffix}), got {out.name}")
    if suffix not in POINT_FORMATS + FRAME_FORMATS:
        raise CliError(
            f"{src}: deform reads frames ({', '.join(FRAME_FORMATS)}) and point sets "
            f"({', '.join(POINT_FORMATS)}), not {suffix or 'a file without an extension'}"
        )
    field = SteadyField(_solved_field(args))
    if suffix in POINT_FORMATS:
        _deform_points(args, field, src, out)
    else:
        _deform_frame(args, field, src, out)


def cmd_simulate(args) -> None:
    state = state_from_field(_solved_field(args))
    run = simulate(
        state, args.duration, args.steps, blend=args.blend, progress=ProgressBar("simulating")
    )
    write_path_atomically(Path(args.output), lambda path: write_trajectory(path, run))
    report = run.report()
    print(
        f"{report['frames']} frames of {report['particles']} particles; energy "
        f"{report['energy']['start']:.6g} -> {report['energy']['end']:.6g} "
        f"(relative drift {report['energy']['relativeDrift']:.2e})"
    )
    for warning in run.warnings:
        print(f"warning: {warning}", file=sys.stderr)


def _positive(kind):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
        if not value > 0 or value != value:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value

    return parse


def add_motion_commands(sub) -> None:
    """Register ``deform`` and ``simulate`` on the ``jetsolve`` subparsers."""
    p = scene_command(
        sub,
        "deform",
        "move a simulation frame (density and other scalars carried, velocity pushed forward) "
        "or a point set (PLY, OBJ) by the scene's flow over an edit time",
        cmd_deform,
    )
    p.add_argument(
        "input",
        nargs="+",
        metavar="INPUT",
        help="a frame (.npz, .vdb or .vti: velocity and/or density and other scalars) "
        "or a point set (.ply, .obj); several frames (a sequence) go to the folder -o, "
        "on a Dask cluster",
    )
    p.add_argument("--time", type=float, required=True, help="edit time T (the flow's units)")
    p.add_argument(
        "--steps", type=_positive(int), default=16, help="RK4 steps along each path (default 16)"
    )
    p.add_argument("--report", metavar="FILE", help="also write the frame's report as JSON")
    p.add_argument(
        "--method",
        choices=("grid", "exact"),
        default="grid",
        help="grid (default): paths on a coarse lattice through the sampled field, checked "
        "against exact paths; exact: every sample's own path",
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="output file, in the input's format; for a sequence the folder OUTDIR (a file of "
        "the same name per frame, and OUTDIR/report.json)",
    )
    add_cluster_arguments(p)
    p = scene_command(
        sub,
        "simulate",
        "run the Hamiltonian dynamics of the scene's solved particles (one shared sigma)",
        cmd_simulate,
    )
    p.add_argument("--duration", type=float, required=True, help="time to run (the flow's units)")
    p.add_argument("--steps", type=_positive(int), required=True, help="RK4 steps (frames - 1)")
    p.add_argument(
        "--blend",
        type=float,
        default=0.0,
        help="pull of the momenta toward the designed ones after each step, 0..1 "
        "(default 0: free motion)",
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="trajectory NPZ: t, q, p, mu, energy per step, sigma, a, and Q (F, n, d, d), each "
        "particle's Jacobian",
    )
