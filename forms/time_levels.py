"""A residual at the levels of a generalized-α step, for a mixed (u, q) state.

The displacement rows are balanced at the α-level state (u at t_{n+1−α_f}), but the constraint
rows (J = 1, the rows of the pressure q) hold at t_{n+1} — imposing a constraint at the α-level
makes its multiplier oscillate (Ambit's observation, see ARCHITECTURE.md). So the displacement
rows take u from the α-level and q from t_{n+1}; the pressure rows take the whole state at
t_{n+1}. A displacement-only residual is simply taken at the α-level.
"""

from __future__ import annotations

import ufl


def residual_at_levels(residual, w, dw, w_alpha, w_end, gdim: int, mixed: bool):
    """`residual` (a 1-form in the test function dw, at the state w) with the displacement rows
    at (u_alpha, q_end) and, if `mixed`, the pressure rows at w_end; w_alpha and w_end are
    state-shaped expressions (the first gdim components displacements)."""
    if not mixed:
        return ufl.replace(residual, {w: w_alpha})
    n = ufl.shape(w)[0]
    rows_u = ufl.as_vector([dw[i] if i < gdim else 0.0 for i in range(n)])
    rows_q = ufl.as_vector([0.0 if i < gdim else dw[i] for i in range(n)])
    w_mix = ufl.as_vector([w_alpha[i] if i < gdim else w_end[i] for i in range(n)])
    R_u = ufl.replace(ufl.replace(residual, {dw: rows_u}), {w: w_mix})
    R_q = ufl.replace(ufl.replace(residual, {dw: rows_q}), {w: w_end})
    return R_u + R_q
