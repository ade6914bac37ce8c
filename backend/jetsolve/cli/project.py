"""``jetsolve project``: fit free jet particles to a sampled velocity field (compression)."""

from __future__ import annotations

import json
from pathlib import Path

from jetsolve.cli.common import CliError, ProgressBar, write_atomically
from jetsolve.errors import SceneError
from jetsolve.scene.document import read_scene_file

__all__ = ["add_project_command", "cmd_project"]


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
    write_atomically(Path(args.output), lambda fh: fh.write(text))
    if args.report:
        write_atomically(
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


def add_project_command(sub) -> None:
    """Register ``project`` on the ``jetsolve`` subparsers."""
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
