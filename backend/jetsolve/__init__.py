"""jetsolve: the numerical core of Jetfield.

Jet-particle fields (kernels, evaluation of u and grad u), trace-constrained momentum solves,
curves, frames and generators, the scene format, streamline tracing, projection of sampled
fields onto particles, and the readers and writers of field files. The conventions (kernel,
index order, signs) are in the repository's ``docs/conventions.md``; the layers in
``docs/architecture.md``.

This module is the public API: the web app and scripts import names from here, never from the
subpackages. ``import jetsolve`` loads nothing heavy (the console script sets BLAS threads
before numpy loads): every name is imported on first use.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> (module, attribute)
_EXPORTS: dict[str, tuple[str, str]] = {}


def _export(module: str, *names: str, **aliases: str) -> None:
    for name in names:
        _EXPORTS[name] = (module, name)
    for public, attribute in aliases.items():
        _EXPORTS[public] = (module, attribute)


_export("jetsolve.errors", "Cancelled", "SceneError")
_export("jetsolve.warmup", "warm_up")
_export("jetsolve.field.jet_field", "FieldSample", "JetField")
_export("jetsolve.field.sampling", "GridSpec", "probe_divergence", "sample_velocity")
_export("jetsolve.field.grid_field", "GridField")
_export("jetsolve.field._pair_sums", "kernel_threads")
_export("jetsolve.solve.momenta", "SolveError", "SolveResult", "solve_momenta")
_export(
    "jetsolve.scene.document",
    "SCHEMA_VERSION",
    "Scene",
    "migrate",
    "parse_scene",
    "read_scene_file",
    "validate_scene",
)
_export("jetsolve.scene.pipeline", "SceneSolution", "free_field", "solve_scene")
_export(
    "jetsolve.trace.streamlines",
    "Streamline",
    "TraceParams",
    "evenly_spaced_2d",
    "trace_streamlines",
)
_export(
    "jetsolve.trace.scene_lines",
    "PreviewSettings",
    "iter_progressive_batches",
    "iter_scene_batches",
    "streamlines_for_scene",
)
_export(
    "jetsolve.fit.field_summary",
    "FieldSlice",
    "FieldSummary",
    "ScalarImage",
    "cell_grid_field",
    "field_slice",
    "scalar_image",
    "summarize",
    SLICE_AXES="AXES",
)
_export("jetsolve.fit.projection", "ProjectionResult", "project")
_export("jetsolve.fit.projection_options", "ProjectionOptions", "machine_cores")
_export("jetsolve.fit.ratio_fit", "RatioFit", "project_to_ratio")
_export("jetsolve.fit.baselines", "raw_bytes")
_export("jetsolve.fit.jetz_io", "JETZ_MEDIA_TYPE", "scene_from_jetz", "store_fit")
_export("jetsolve.formats.jetz", "JetzParticles", "jetz_size", "read_jetz", "write_jetz")
_export(
    "jetsolve.formats.registry", "FORMATS", "GRID_FORMATS", "FormatSpec", "get_format", "read_field"
)
_export("jetsolve.formats.axes", "PRESETS")
_export("jetsolve.formats.grid", "ImportedField")
_export("jetsolve.formats.vdb", "VdbUnavailable", "vdb_status")
_export(
    "jetsolve.formats.particles",
    "particle_table",
    "write_particles_csv",
    "write_particles_json",
)
_export("jetsolve.export.fields", "VTI_ARRAYS", "ExportReport", "export_field")
_export("jetsolve.export.guides", "write_streamlines")
_export("jetsolve.dynamics.simulate", "Trajectory", "simulate", "state_from_field")
_export("jetsolve.timeline.keyframes", "Keyframe", "Timeline")
_export("jetsolve.scene.timeline", "timeline_of")
_export("jetsolve.export.sequence", "SequenceReport", "export_sequence", "static_timeline")
_export("jetsolve.formats.frame", "Frame")
_export("jetsolve.formats.frame_files", "FRAME_FORMATS", "read_frame", "write_frame")
_export("jetsolve.deform.flow", "SteadyField")
_export("jetsolve.deform.frame", "DeformReport", "deform_frame", DEFORM_METHODS="METHODS")
_export("jetsolve.deform.preview", "DeformedSlice", "deformed_slice", "scalar_spline")

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    try:
        module, attribute = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'jetsolve' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
