/**
 * The velocity field of solved jet particles, evaluated in the browser (arrows, tracers).
 * Same closed forms as backend/jetsolve/field.py (conventions.md): for particle b with
 * x = point - q_b, s = 1/sigma_b^2, phi = exp(-s |x|^2), c = 2 s / (d - 1),
 *
 *     u_i(x) = K_ij(x) p_j - mu[j][k] d_k K_ij(x),
 *     K = [(1-a) I + a (c x x^T + (1 - c r^2) I)] phi
 *
 * contracted per pair in O(d^2): with A v = v + a c (x (x.v) - r^2 v), w = mu x, v = mu^T x,
 * t = trace(mu), u = phi B with B = A p - a c (v + x t - 2 w) + 2 s A w (gradient: field.py notes).
 *
 * Truncation: pairs farther than rho_c sigma_b are dropped, rho_c = cutoffRatio(tol). Per
 * backend/jetsolve/truncation.py the error at any point is then at most tol * sum(m_b) for the
 * velocity and tol * sum(m_b / sigma_b) for the gradient, over the dropped particles, with
 * m_b = |p_b| + ||mu_b||_F / sigma_b. Default tol = 1e-9 (rho_c = 5.457); tol = 0 sums every pair.
 */

/** A solved (free) particle: momentum given, mu for 1-jets (absent or null: a 0-jet). */
export interface FieldParticle {
  readonly position: readonly number[];
  readonly sigma: number;
  readonly momentum?: readonly number[];
  readonly mu?: readonly (readonly number[])[] | null;
}

export interface JetFieldOptions {
  readonly dim: 2 | 3;
  /** Kernel blend: 1 divergence-free, 0 Gaussian. */
  readonly a: number;
  /** Relative truncation tolerance in [0, 1); 0 evaluates every pair. Default 1e-9. */
  readonly tol?: number;
}

export const DEFAULT_TOL = 1e-9;
const C1 = 3 + Math.sqrt(3);

/** P_u(rho) of truncation.py: per-pair velocity bound factor. */
export function velocityEnvelope(rho: number): number {
  return Math.max(1 + 2 * rho * rho, 2 * (C1 + 1) * rho + 4 * rho ** 3);
}

/** P_g(rho) of truncation.py: per-pair gradient bound factor (units of m_b / sigma_b). */
export function gradientEnvelope(rho: number): number {
  return 2 * C1 * rho + 14 + (4 + 4 * C1) * rho * rho + 2 * rho * velocityEnvelope(rho);
}

/**
 * Smallest rho_c >= 2 with exp(-rho^2) max(P_u, P_g) <= tol beyond it (bisection; the function
 * decreases past 2).
 */
export function cutoffRatio(tol: number): number {
  if (!(tol > 0 && tol < 1)) throw new RangeError(`tol must be in (0, 1), got ${tol}`);
  const f = (rho: number) =>
    -rho * rho + Math.log(Math.max(velocityEnvelope(rho), gradientEnvelope(rho))) - Math.log(tol);
  if (f(2) <= 0) return 2;
  let lo = 2;
  let hi = 40;
  for (let k = 0; k < 80; k++) {
    const mid = 0.5 * (lo + hi);
    if (f(mid) > 0) lo = mid;
    else hi = mid;
  }
  return hi;
}

/** m_b = |p_b| + ||mu_b||_F / sigma_b (the mass in the truncation bound). */
export function particleMass(p: FieldParticle): number {
  const pn = Math.hypot(...(p.momentum ?? [0]));
  const mn = p.mu ? Math.hypot(...p.mu.flat()) : 0;
  return pn + mn / p.sigma;
}

function finiteArray(name: string, value: unknown, length: number): number[] {
  if (
    !Array.isArray(value) ||
    value.length !== length ||
    !value.every((x) => typeof x === 'number' && Number.isFinite(x))
  ) {
    throw new RangeError(`${name} must be ${length} finite numbers, got ${JSON.stringify(value)}`);
  }
  return value as number[];
}

/** Velocity (d) and gradient (d*d, row-major: gradient[i*d + l] = du_i/dx_l) at one point. */
export interface FieldSample {
  velocity: Float64Array;
  gradient: Float64Array;
}

/** An immutable field of particles; evaluation allocates nothing per pair. */
export class JetField {
  readonly dim: 2 | 3;
  readonly a: number;
  readonly tol: number;
  readonly n: number;
  /** rho_c: pairs beyond rho_c sigma_b are dropped (Infinity when tol = 0). */
  readonly cutoff: number;
  private readonly q: Float64Array;
  private readonly p: Float64Array;
  private readonly mu: Float64Array;
  private readonly hasMu: Uint8Array;
  private readonly s: Float64Array;
  private readonly ac: Float64Array;
  private readonly cut2: Float64Array;
  // scratch of one point (d and d*d numbers)
  private readonly x = new Float64Array(3);
  private readonly w = new Float64Array(3);
  private readonly v = new Float64Array(3);
  private readonly b = new Float64Array(3);

  constructor(particles: readonly FieldParticle[], options: JetFieldOptions) {
    const { dim, a } = options;
    const tol = options.tol ?? DEFAULT_TOL;
    if (dim !== 2 && dim !== 3) throw new RangeError(`dim must be 2 or 3, got ${dim}`);
    if (!(a >= 0 && a <= 1)) throw new RangeError(`a must be in [0, 1], got ${a}`);
    if (!(tol >= 0 && tol < 1)) throw new RangeError(`tol must be in [0, 1), got ${tol}`);
    this.dim = dim;
    this.a = a;
    this.tol = tol;
    this.cutoff = tol === 0 ? Infinity : cutoffRatio(tol);
    const n = particles.length;
    this.n = n;
    const d = dim;
    this.q = new Float64Array(n * d);
    this.p = new Float64Array(n * d);
    this.mu = new Float64Array(n * d * d);
    this.hasMu = new Uint8Array(n);
    this.s = new Float64Array(n);
    this.ac = new Float64Array(n);
    this.cut2 = new Float64Array(n);
    particles.forEach((particle, b) => {
      this.q.set(finiteArray(`particles[${b}].position`, particle.position, d), b * d);
      if (particle.momentum === undefined)
        throw new RangeError(`particles[${b}].momentum is missing (an unsolved particle)`);
      this.p.set(finiteArray(`particles[${b}].momentum`, particle.momentum, d), b * d);
      const sigma = particle.sigma;
      if (!(typeof sigma === 'number' && sigma > 0 && Number.isFinite(sigma)))
        throw new RangeError(`particles[${b}].sigma must be > 0, got ${sigma}`);
      const mu: readonly (readonly number[])[] | null | undefined = particle.mu;
      if (mu) {
        if (!Array.isArray(mu as unknown) || mu.length !== d)
          throw new RangeError(
            `particles[${b}].mu must be a ${d}x${d} matrix, got ${JSON.stringify(mu)}`,
          );
        mu.forEach((row, j) =>
          this.mu.set(finiteArray(`particles[${b}].mu[${j}]`, row, d), b * d * d + j * d),
        );
        this.hasMu[b] = mu.some((row) => row.some((m) => m !== 0)) ? 1 : 0;
      }
      const s = 1 / (sigma * sigma);
      this.s[b] = s;
      this.ac[b] = (a * 2 * s) / (d - 1);
      const rc = this.cutoff * sigma;
      this.cut2[b] = rc * rc;
    });
  }

  /** Velocity at `point` (d numbers) into `out` (from `offset`); returns `out`. */
  velocityAt(
    point: ArrayLike<number>,
    out: Float64Array = new Float64Array(this.dim),
    offset = 0,
    pointOffset = 0,
  ): Float64Array {
    this.evaluate(point, pointOffset, out, offset, null);
    return out;
  }

  /** Velocity and gradient at `point`. */
  sample(point: ArrayLike<number>): FieldSample {
    const velocity = new Float64Array(this.dim);
    const gradient = new Float64Array(this.dim * this.dim);
    this.evaluate(point, 0, velocity, 0, gradient);
    return { velocity, gradient };
  }

  /** Velocities at m points packed as (m, d) into a new (m, d) array. */
  velocities(points: ArrayLike<number>): Float64Array {
    const m = Math.floor(points.length / this.dim);
    const out = new Float64Array(m * this.dim);
    for (let k = 0; k < m; k++) this.evaluate(points, k * this.dim, out, k * this.dim, null);
    return out;
  }

  private evaluate(
    point: ArrayLike<number>,
    po: number,
    vel: Float64Array,
    vo: number,
    grad: Float64Array | null,
  ): void {
    const d = this.dim;
    const dd = d * d;
    const { q, p, mu, hasMu, s: sArr, ac: acArr, cut2, x, w, v, b: B } = this;
    for (let i = 0; i < d; i++) vel[vo + i] = 0;
    if (grad) grad.fill(0);
    for (let b = 0; b < this.n; b++) {
      let r2 = 0;
      for (let i = 0; i < d; i++) {
        const xi = point[po + i] - q[b * d + i];
        x[i] = xi;
        r2 += xi * xi;
      }
      if (r2 > cut2[b]) continue;
      const s = sArr[b];
      const ac = acArr[b];
      const phi = Math.exp(-s * r2);
      const pb = b * d;
      // B = A p
      let xp = 0;
      for (let i = 0; i < d; i++) xp += x[i] * p[pb + i];
      for (let i = 0; i < d; i++) B[i] = p[pb + i] + ac * (x[i] * xp - r2 * p[pb + i]);
      const one = hasMu[b] === 1;
      const mb = b * dd;
      let tr = 0;
      let xw = 0;
      if (one) {
        for (let i = 0; i < d; i++) {
          let wi = 0;
          let vi = 0;
          for (let k = 0; k < d; k++) {
            wi += mu[mb + i * d + k] * x[k];
            vi += mu[mb + k * d + i] * x[k];
          }
          w[i] = wi;
          v[i] = vi;
          tr += mu[mb + i * d + i];
          xw += x[i] * wi;
        }
        // B += -ac (v + x t - 2 w) + 2 s A w
        for (let i = 0; i < d; i++) {
          const aw = w[i] + ac * (x[i] * xw - r2 * w[i]);
          B[i] += -ac * (v[i] + x[i] * tr - 2 * w[i]) + 2 * s * aw;
        }
      }
      for (let i = 0; i < d; i++) vel[vo + i] += B[i] * phi;
      if (!grad) continue;
      for (let i = 0; i < d; i++) {
        for (let l = 0; l < d; l++) {
          const delta = i === l ? 1 : 0;
          let g = ac * (xp * delta + x[i] * p[pb + l] - 2 * p[pb + i] * x[l]);
          if (one) {
            const aMu = mu[mb + i * d + l] + ac * (x[i] * v[l] - r2 * mu[mb + i * d + l]);
            g -= ac * (mu[mb + l * d + i] + tr * delta - 2 * mu[mb + i * d + l]);
            g += 2 * s * (ac * (xw * delta + x[i] * w[l] - 2 * w[i] * x[l]) + aMu);
          }
          g -= 2 * s * B[i] * x[l];
          grad[i * d + l] += g * phi;
        }
      }
    }
  }
}
