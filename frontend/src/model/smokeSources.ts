/**
 * What the 2D and 3D smoke previews (smoke.ts, smoke3d.ts) share: the checks of their options
 * and sources, Gaussian stamps added to a density, and the density's peak (mass and centroid are
 * densityGrid.ts's). Plain TypeScript, no DOM.
 */

/** A Gaussian source: centre, radius (its sigma) and mass (a puff) or mass rate (an emitter). */
export interface SmokeSource {
  readonly position: readonly number[];
  readonly radius: number;
  readonly amount: number;
}

/** A Gaussian stamp normalised to unit mass on the grid: cell indices and weights. */
export interface Stamp {
  readonly cells: Int32Array;
  readonly weights: Float32Array;
}

/** RangeError naming the bad value of a smoke grid's resolution, velocity nodes or dissipation. */
export function checkSmokeOptions(resolution: number, nodes: number, dissipation: number): void {
  if (!(Number.isInteger(resolution) && resolution >= 2))
    throw new RangeError(`resolution must be an integer >= 2, got ${resolution}`);
  if (!(Number.isInteger(nodes) && nodes >= 2))
    throw new RangeError(`velocityNodes must be an integer >= 2, got ${nodes}`);
  if (!(dissipation >= 0 && Number.isFinite(dissipation)))
    throw new RangeError(`dissipation must be a finite number >= 0, got ${dissipation}`);
}

/** RangeError naming the bad field of a puff or emitter (`name`) in `dim` dimensions. */
export function checkSource(name: string, source: SmokeSource, dim: 2 | 3): void {
  const position = source.position.slice(0, dim);
  if (source.position.length < dim || !position.every(Number.isFinite))
    throw new RangeError(`${name}.position must be ${dim} finite numbers`);
  if (!(source.radius > 0 && Number.isFinite(source.radius)))
    throw new RangeError(`${name}.radius must be > 0, got ${source.radius}`);
  if (!(source.amount >= 0 && Number.isFinite(source.amount)))
    throw new RangeError(`${name}.amount must be a finite number >= 0, got ${source.amount}`);
}

/** Add `mass` of a unit-mass stamp to `density`. */
export function addStamp(density: Float32Array, stamp: Stamp, mass: number): void {
  const { cells, weights } = stamp;
  for (let q = 0; q < cells.length; q++) density[cells[q]] += mass * weights[q];
}

/** Largest value of a density (0 when empty). */
export function peakOf(density: Float32Array): number {
  let peak = 0;
  for (let c = 0; c < density.length; c++) peak = Math.max(peak, density[c]);
  return peak;
}
