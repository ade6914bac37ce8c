"""``jetsolve project``: fit free jet particles to a sampled velocity field (compression).

``-o fit.jetz`` writes the compact particle file (docs/jetz.md), any other name the scene
document of free particles.  ``--ratio R`` chooses the lattice, order and sigma so that the
.jetz file is R:1 against the raw float32 samples (``fit.ratio_fit``).  Several inputs (or
``-o`` a folder) are a frame sequence: ``cli.sequence`` runs them on a Dask cluster.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from jetsolve.cli.common import CliError, ProgressBar, write_atomically
from jetsolve.cli.sequence import add_cluster_arguments, run_project_frames, wants_sequence
from jetsolve.errors import SceneError
from jetsolve.scene.document import read_scene_file

__all__ = ["add_project_command", "cmd_project"]


def _check_ratio_arguments(args) -> None:
    if args.ratio is None:
        return
    if not args.ratio > 1:
        raise CliError(f"--ratio must be > 1, got {args.ratio:g}")
    clashes = [
        name
        for name, value in (
            ("--particles", args.particles),
            ("--spacing", args.spacing),
            ("--spacing-voxels", args.spacing_voxels),
            ("--warm-start", args.warm_start),
        )
        if value is not None
    ]
    if args.layout != "grid":
        clashes.append("--layout")
    if clashes:
        raise CliError(
            f"--ratio chooses the layout and the particle count: drop {', '.join(clashes)}"
        )


def cmd_project(args) -> None:
    from jetsolve.field.grid_field import GridField
    from jetsolve.fit.projection import project
    from jetsolve.fit.projection_options import ProjectionOptions, machine_cores
    from jetsolve.fit.ratio_fit import project_to_ratio
    from jetsolve.formats.registry import read_field

    _check_ratio_arguments(args)
    if wants_sequence(args):
        run_project_frames(args)
        return
    _refuse_cluster_options(args)
    args.field = args.field[0]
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
        order=args.order or 0,
        ridge=args.ridge,
        seed=args.seed,
        method=args.method,
        precision=args.precision,
        cores=machine_cores(),
        **({"maxiter": args.max_iterations} if args.max_iterations is not None else {}),
    )
    metadata = {"source": Path(args.field).name}
    warm = None
    if args.warm_start is not None:
        try:
            warm = read_scene_file(args.warm_start)
        except SceneError as exc:
            raise CliError(f"--warm-start {args.warm_start}: {exc}") from None
    bar = ProgressBar("projecting")
    if args.ratio is not None:
        orders = (args.order,) if args.order is not None else (0, 1)
        result = project_to_ratio(
            data, args.ratio, options, orders=orders, metadata=metadata, progress=bar
        ).result
    else:
        try:
            result = project(data, options, progress=bar, warm_start=warm, metadata=metadata)
        except SceneError as exc:
            raise CliError(f"--warm-start {args.warm_start}: {exc}") from None
    out = Path(args.output)
    if out.suffix.lower() == ".jetz":
        payload = result.jetz
    else:
        doc = result.scene_document(data.grid.bounds_min, data.grid.bounds_max)
        payload = json.dumps(doc, indent=1).encode()
    input_bytes = os.path.getsize(args.field)
    r = result.report
    report = dict(
        r,
        input=str(args.field),
        inputBytes=input_bytes,
        inputRatio=input_bytes / r["bytes"]["jetz"],
        output=str(out),
        sweep=[row.__dict__ for row in result.sweep],
    )
    write_atomically(out, lambda fh: fh.write(payload))
    if args.report:
        write_atomically(
            Path(args.report), lambda fh: fh.write(json.dumps(report, indent=2).encode())
        )
    _print_summary(report)


def _refuse_cluster_options(args) -> None:
    given = [
        f"--{name.replace('_', '-')}"
        for name in ("scheduler", "workers", "chain")
        if getattr(args, name, None) is not None
    ]
    if given:
        raise CliError(
            f"{', '.join(given)} run a frame sequence: give several frames, or -o a folder"
        )


def _print_summary(r: dict) -> None:
    print(
        f"{r['particles']} particles (order {r['order']}, sigma {r['sigma']:.4g}, {r['layout']}): "
        f"relative L2 error {r['relativeL2']:.3e}"
    )
    print(
        f".jetz: {r['bytes']['jetz']} bytes ({r['storage']['precision']}), "
        f"{r['compressionRatio']:.1f}:1 against the raw float32 samples, "
        f"{r['inputRatio']:.1f}:1 against the input file"
    )
    storage = r["storage"]
    if storage["precision"] != "float32":
        print(f"{storage['precision']} adds {storage['addedRelativeL2']:.2e} relative L2")
    elif storage.get("mantissaBits", 23) < 23:
        print(
            f"mantissas rounded to {storage['mantissaBits']} bits to fit the budget: "
            f"adds {storage['addedRelativeL2']:.2e} relative L2"
        )
    for row in r["comparison"]:
        print(
            f"  {row['method']:16s} {row['bytes']:>10d} B  relative L2 {row['relative_l2']:.3e}  "
            f"max {row['max_abs']:.3g}  p99 {row['p99']:.3g}  div mean {row['divergence_mean']:.2e}"
        )
    print(r["verdict"])
    warm_note = ", from the warm start" if r.get("warmStart", {}).get("used") else ""
    print(
        f"solver: {r['method']}, {r['iterations']} iterations{warm_note}; "
        f"{r['convergence']['reason']}"
    )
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
    p.add_argument(
        "field",
        nargs="+",
        metavar="FIELD",
        help="sampled field: .npz, .vti, .vdb, .fga or .vf; several (a frame sequence) write "
        "OUTDIR/<stem>.jetz each and OUTDIR/report.json on a Dask cluster",
    )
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
    p.add_argument(
        "--ratio",
        type=float,
        metavar="R",
        help="make the .jetz file R:1 against the raw float32 samples: lattice, count, order "
        "and sigma are chosen for the least held-out error",
    )
    p.add_argument(
        "--precision",
        choices=("float32", "float16"),
        default="float32",
        help="storage of the .jetz arrays (float16: half the bytes, the added error reported)",
    )
    p.add_argument(
        "--order",
        type=int,
        choices=(0, 1),
        default=None,
        help="0-jets or 1-jets (default 0; with --ratio, whichever wins on held-out error)",
    )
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
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="fit.jetz (compact particle file) or a scene JSON of free particles; for a "
        "sequence, the folder OUTDIR",
    )
    add_cluster_arguments(p)
    p.set_defaults(func=cmd_project)
