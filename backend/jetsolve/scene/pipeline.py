"""From a scene document to a solved field: the one path the CLI, API and exports share.

A scene holds free particles (momentum given), constrained particles (targets)
and elements (generators that make constrained particles).  Solving expands the
elements, solves every constraint around the free particles' field and returns
the total field plus a report.  Particles that carry an ``element`` id in the
input are outputs of an earlier solve of that element: they are regenerated, so
solving a solved scene gives the same scene again.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from dataclasses import field as dataclass_field

import numpy as np

from jetsolve.errors import SceneError
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, probe_divergence
from jetsolve.geometry.layouts import MAX_POINTS
from jetsolve.scene.document import Scene, parse_scene
from jetsolve.scene.expansion_cache import expand_element_cached
from jetsolve.solve.combined import relative_gradient_targets
from jetsolve.solve.momenta import SolveError, SolveResult, solve_momenta

__all__ = [
    "PROBE_RESOLUTION",
    "Constraints",
    "SceneSolution",
    "gather_constraints",
    "free_field",
    "solve_scene",
]

#: Probe grid of ``SceneSolution.max_divergence`` (cheap enough for every live edit).
PROBE_RESOLUTION = {2: (16, 16), 3: (8, 8, 8)}


@dataclass(frozen=True)
class Constraints:
    """Constrained particles gathered from a scene, with where each came from.

    ``sources[k]`` is a JSON pointer to what made particle k: ``/particles/3`` or
    ``/elements/1``; ``element_ids[k]`` is the generating element's id or None.
    """

    positions: np.ndarray
    sigma: np.ndarray
    order: np.ndarray
    target_velocity: np.ndarray
    target_gradient: np.ndarray
    relative: np.ndarray
    sources: tuple
    element_ids: tuple
    particle_ids: tuple
    notes: tuple = ()


@dataclass(frozen=True)
class SceneSolution:
    """A solved scene: the total field, the solve report and the solved document."""

    scene: Scene
    field: JetField
    constraints: Constraints
    solve: SolveResult | None
    free_count: int
    warnings: tuple = dataclass_field(default=())

    def report(self) -> dict:
        """JSON-ready summary: counts, residuals, condition, removed traces, warnings."""
        out = {
            "particles": int(self.field.n),
            "constrained": int(self.constraints.positions.shape[0]),
            "free": int(self.free_count),
            "maxDivergence": self.max_divergence(),
            "warnings": list(self.warnings),
        }
        if self.solve is not None:
            removed = self.solve.removed_trace
            out.update(
                residual=self.solve.residual,
                velocityResidual=self.solve.velocity_residual,
                gradientResidual=self.solve.gradient_residual,
                condition=self.solve.condition,
                method=self.solve.method,
                removedTrace=[
                    {"source": self.constraints.sources[k], "trace": float(removed[k])}
                    for k in np.flatnonzero(np.abs(removed) > 0)
                ],
            )
        return out

    def max_divergence(self) -> float:
        """max |div u| (analytic) on a coarse probe grid of the bounds: ~0 for a = 1."""
        res = PROBE_RESOLUTION[self.scene.dim]
        grid = GridSpec(res, self.scene.bounds_min, self.scene.bounds_max)
        return probe_divergence(self.field, grid) if self.field.n else 0.0

    def to_document(self) -> dict:
        """The solved scene document: every particle free (momentum, mu), elements kept."""
        doc = {
            "schemaVersion": 1,
            "dim": self.scene.dim,
            "kernel": {"a": self.scene.kernel_a},
            "bounds": {
                "min": self.scene.bounds_min.tolist(),
                "max": self.scene.bounds_max.tolist(),
            },
            "particles": _solved_particles(self),
            "elements": [dict(e) for e in self.scene.elements],
        }
        for key in ("name", "description", "meta"):
            value = getattr(self.scene, key, None)
            if value:
                doc[key] = value
        return doc


def gather_constraints(scene: Scene, max_constrained: int | None = None) -> Constraints:
    """Constrained particles of a scene: explicit ones first, then each element's.

    ``max_constrained``: refuse (SceneError at the element) a scene with more
    constrained particles, explicit and generated; an element is refused before it
    is expanded past what is left of the limit.
    """
    d = scene.dim
    budget = None
    if max_constrained is not None:
        budget = max_constrained - sum(
            1 for p in scene.particles if not p.is_free and p.element is None
        )
    rows = []  # (position, sigma, order, tv, tg, relative, source, element_id, particle_id)
    notes = []
    for k, spec in enumerate(scene.particles):
        if spec.is_free or spec.element is not None:
            continue
        tg = spec.target_gradient if spec.target_gradient is not None else np.zeros((d, d))
        rows.append(
            (
                spec.position,
                spec.sigma,
                spec.order,
                spec.target_velocity,
                tg,
                False,
                f"/particles/{k}",
                None,
                spec.id,
            )
        )
    for k, element in enumerate(scene.elements):
        left = MAX_POINTS if budget is None else budget
        try:
            if left < 1:
                raise ValueError(
                    f"the particles before it already reach the limit of {max_constrained} "
                    "constrained particles"
                )
            gen = expand_element_cached(element, d, max_particles=min(left, MAX_POINTS))
        except ValueError as exc:
            message = (
                str(exc)
                if budget is None
                else f"{exc} (a scene may expand to at most {max_constrained} constrained "
                "particles)"
            )
            raise SceneError(f"/elements/{k}", message) from None
        if budget is not None:
            budget -= len(gen.positions)
        tg_all = (
            gen.target_gradient
            if gen.target_gradient is not None
            else np.zeros((len(gen.positions), d, d))
        )
        relative = gen.order == 1 and gen.gradient_mode == "relative"
        if gen.removed_trace:
            notes.append(
                f"removed trace {gen.removed_trace:.4g} from the gradient template of element "
                f"{gen.element_id!r}"
            )
        for i in range(len(gen.positions)):
            rows.append(
                (
                    gen.positions[i],
                    gen.sigma[i],
                    gen.order,
                    gen.target_velocity[i],
                    tg_all[i],
                    relative,
                    f"/elements/{k}",
                    gen.element_id,
                    None,
                )
            )
    if not rows:
        return Constraints(
            np.zeros((0, d)),
            np.zeros(0),
            np.zeros(0, int),
            np.zeros((0, d)),
            np.zeros((0, d, d)),
            np.zeros(0, bool),
            (),
            (),
            (),
            tuple(notes),
        )
    cols = list(zip(*rows))
    return Constraints(
        positions=np.array(cols[0], dtype=float),
        sigma=np.array(cols[1], dtype=float),
        order=np.array(cols[2], dtype=int),
        target_velocity=np.array(cols[3], dtype=float),
        target_gradient=np.array(cols[4], dtype=float),
        relative=np.array(cols[5], dtype=bool),
        sources=tuple(cols[6]),
        element_ids=tuple(cols[7]),
        particle_ids=tuple(cols[8]),
        notes=tuple(notes),
    )


def free_field(scene: Scene, tol: float = 1e-9) -> JetField:
    """The field of the scene's free particles (those not made by an element)."""
    d = scene.dim
    free = [p for p in scene.particles if p.is_free and p.element is None]
    if not free:
        return JetField(np.zeros((0, d)), np.zeros((0, d)), None, 1.0, a=scene.kernel_a, tol=tol)
    mu = np.array([p.mu if p.mu is not None else np.zeros((d, d)) for p in free], dtype=float)
    return JetField(
        np.array([p.position for p in free]),
        np.array([p.momentum for p in free]),
        mu,
        np.array([p.sigma for p in free]),
        a=scene.kernel_a,
        tol=tol,
    )


def solve_scene(
    doc_or_scene, *, ridge: float = 0.0, tol: float = 1e-9, max_constrained: int | None = None
) -> SceneSolution:
    """Validate, expand and solve a scene (at most ``max_constrained``: ``gather_constraints``).

    Raises
    ------
    SceneError
        Invalid document, a bad element, or a system that cannot be solved
        (the path points at the particle or element concerned).
    """
    scene = doc_or_scene if isinstance(doc_or_scene, Scene) else parse_scene(doc_or_scene)
    background = free_field(scene, tol)
    cons = gather_constraints(scene, max_constrained)
    if cons.positions.shape[0] == 0:
        return SceneSolution(scene, background, cons, None, background.n, ())
    try:
        gradients = cons.target_gradient
        if cons.relative.any():
            gradients = relative_gradient_targets(
                cons.positions,
                cons.sigma,
                cons.target_velocity,
                gradients,
                cons.relative,
                a=scene.kernel_a,
                background=background,
                ridge=ridge,
                tol=tol,
            )
        result = solve_momenta(
            cons.positions,
            cons.sigma,
            cons.target_velocity,
            cons.order,
            gradients,
            a=scene.kernel_a,
            background=background,
            ridge=ridge,
            tol=tol,
        )
    except SolveError as exc:
        raise SceneError(_locate(exc, cons), str(exc)) from None
    total = _total_field(cons, result, background, scene.kernel_a, tol)
    return SceneSolution(scene, total, cons, result, background.n, cons.notes + result.warnings)


def _locate(exc: SolveError, cons: Constraints) -> str:
    """Pointer of the first particle a solve error names, else the particles as a whole."""
    match = re.search(r"particles? (\d+)", str(exc))
    if match and int(match.group(1)) < len(cons.sources):
        return cons.sources[int(match.group(1))]
    return "/particles" if not cons.element_ids or cons.element_ids[0] is None else "/elements"


def _total_field(cons, result, background, a, tol) -> JetField:
    d = cons.positions.shape[1]
    bmu = background.mu if background.mu is not None else np.zeros((background.n, d, d))
    return JetField(
        np.concatenate([cons.positions, background.positions]),
        np.concatenate([result.momenta, background.momenta]),
        np.concatenate([result.mu, bmu]),
        np.concatenate([cons.sigma, background.sigma]),
        a=a,
        tol=tol,
    )


def _solved_particles(sol: SceneSolution) -> list[dict]:
    out = []
    cons, res = sol.constraints, sol.solve
    for k in range(cons.positions.shape[0]):
        p = {
            "position": cons.positions[k].tolist(),
            "sigma": float(cons.sigma[k]),
            "order": int(cons.order[k]),
            "momentum": res.momenta[k].tolist(),
        }
        if cons.order[k] == 1:
            p["mu"] = res.mu[k].tolist()
        if cons.particle_ids[k] is not None:
            p["id"] = cons.particle_ids[k]
        if cons.element_ids[k] is not None:
            p["element"] = cons.element_ids[k]
        out.append(p)
    for spec in sol.scene.particles:
        if spec.is_free and spec.element is None:
            p = {
                "position": spec.position.tolist(),
                "sigma": float(spec.sigma),
                "order": int(spec.order),
                "momentum": spec.momentum.tolist(),
            }
            if spec.order == 1:
                p["mu"] = spec.mu.tolist()
            if spec.id is not None:
                p["id"] = spec.id
            out.append(p)
    return out
