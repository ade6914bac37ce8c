"""Third derivatives of the kernel K_a, which the jet-particle dynamics needs.

The force on a 1-jet pairs its matrix momentum with the second derivatives of the velocity,
and the velocity of a 1-jet already holds one derivative of K; hence a third. With K = A phi
(``gaussian.py``), A quadratic in x (so its third derivatives vanish) and phi = exp(-s r^2)::

    d_klm (A phi) = A phi_klm + A_k phi_lm + A_l phi_km + A_m phi_kl
                    + A_kl phi_m + A_km phi_l + A_lm phi_k
    phi_k   = -2 s x_k phi
    phi_kl  = (4 s^2 x_k x_l - 2 s delta_kl) phi
    phi_klm = (-8 s^3 x_k x_l x_m + 4 s^2 (delta_kl x_m + delta_km x_l + delta_lm x_k)) phi

Index order extends ``kernel_jet``'s: ``dddK[..., i, j, k, l, m] = d_m d_l d_k K_ij``.
"""

from __future__ import annotations

import numpy as np

from jetsolve.kernel.gaussian import kernel_coefficients

__all__ = ["kernel_third"]


def kernel_third(x, sigma, a: float = 1.0) -> np.ndarray:
    """d_m d_l d_k K_ij at displacements ``x`` (m, d); returns shape (m, d, d, d, d, d)."""
    x = np.asarray(x, dtype=float)
    m, d = x.shape
    s, ac = kernel_coefficients(np.broadcast_to(np.asarray(sigma, float), (m,)), d, a)
    eye = np.eye(d)
    r2 = np.einsum("mi,mi->m", x, x)
    phi = np.exp(-s * r2)

    A = eye + ac[:, None, None] * (x[:, :, None] * x[:, None, :] - r2[:, None, None] * eye)
    dA = ac[:, None, None, None] * (  # dA[m, i, j, k] = d_k A_ij
        np.einsum("ik,mj->mijk", eye, x)
        + np.einsum("mi,jk->mijk", x, eye)
        - 2.0 * np.einsum("mk,ij->mijk", x, eye)
    )
    ddA = (
        ac[:, None, None, None, None]
        * (  # ddA[m, i, j, k, l] = d_l d_k A_ij
            np.einsum("ik,jl->ijkl", eye, eye)
            + np.einsum("il,jk->ijkl", eye, eye)
            - 2.0 * np.einsum("kl,ij->ijkl", eye, eye)
        )[None]
    )

    s1 = s[:, None]
    f1 = -2.0 * s1 * x  # phi_k / phi
    f2 = 4.0 * (s * s)[:, None, None] * np.einsum("mk,ml->mkl", x, x) - 2.0 * s[:, None, None] * eye
    xdelta = (
        np.einsum("kl,mn->mkln", eye, x)
        + np.einsum("kn,ml->mkln", eye, x)
        + np.einsum("ln,mk->mkln", eye, x)
    )
    f3 = (
        -8.0 * (s**3)[:, None, None, None] * np.einsum("mk,ml,mn->mkln", x, x, x)
        + 4.0 * (s * s)[:, None, None, None] * xdelta
    )

    out = np.einsum("mij,mkln->mijkln", A, f3)
    out += np.einsum("mijk,mln->mijkln", dA, f2)
    out += np.einsum("mijl,mkn->mijkln", dA, f2)
    out += np.einsum("mijn,mkl->mijkln", dA, f2)
    out += np.einsum("mijkl,mn->mijkln", ddA, f1)
    out += np.einsum("mijkn,ml->mijkln", ddA, f1)
    out += np.einsum("mijln,mk->mijkln", ddA, f1)
    return out * phi[:, None, None, None, None, None]
