/**
 * Vorticity and divergence from a velocity gradient stored as grad[i * d + l] = du_i / dx_l
 * (docs/conventions.md: row i the component, column l the direction).
 *
 * 2D: omega = du_y/dx - du_x/dy, a signed number (positive: counter-clockwise spin).
 * 3D: omega = curl u = (du_z/dy - du_y/dz, du_x/dz - du_z/dx, du_y/dx - du_x/dy).
 */

/** The signed 2D vorticity of a 2x2 gradient. */
export function vorticity2D(grad: ArrayLike<number>): number {
  return grad[2] - grad[1];
}

/** The 3D vorticity vector of a 3x3 gradient, into `out` (from `at`); returns `out`. */
export function vorticity3D(
  grad: ArrayLike<number>,
  out: Float64Array = new Float64Array(3),
  at = 0,
): Float64Array {
  out[at] = grad[7] - grad[5];
  out[at + 1] = grad[2] - grad[6];
  out[at + 2] = grad[3] - grad[1];
  return out;
}

/** The divergence (trace of the gradient) in `dim` dimensions. */
export function divergence(grad: ArrayLike<number>, dim: 2 | 3): number {
  return dim === 2 ? grad[0] + grad[3] : grad[0] + grad[4] + grad[8];
}
