"""The scene's side of a path: Π(w, λ) = Π_int(w) − λ L(w), the response r(w), admissibility."""

from __future__ import annotations

from typing import Callable

import numpy as np
import ufl
from dolfinx import fem

from forms.functionals import ScalarFunctional


class LoadedSystem:
    """Π_int(w), the load functional L(w), the load λ (a fem.Constant) and the response r(w)
    (by default L), with the unknown's Dirichlet conditions. The equilibrium residual, its
    tangent and the two border vectors are compiled here from ufl.derivative of the potential."""

    def __init__(self, w: fem.Function, bcs, internal_energy, load_functional, load: fem.Constant,
                 response=None, admissible: Callable[[], tuple[bool, str]] | None = None,
                 diagnostics: Callable[[], dict] | None = None, metric_dofs: np.ndarray | None = None):
        self.w, self.bcs, self.load = w, list(bcs), load
        # the owned dofs whose change the arc length measures (with ψ > 0); None: all
        self.metric_dofs = metric_dofs
        V = w.function_space
        dw, du = ufl.TestFunction(V), ufl.TrialFunction(V)
        potential = internal_energy - load * load_functional
        R = ufl.derivative(potential, w, dw)
        self.R = fem.form(R)
        self.K = fem.form(ufl.derivative(R, w, du))
        self.R_load = fem.form(-ufl.derivative(load_functional, w, dw))   # ∂R/∂λ
        # r = L (the default): its gradient is −R_λ, which the bordered tangent copies
        self.response_is_load = response is None
        response = load_functional if response is None else response
        self.r = ScalarFunctional(response, w.function_space.mesh.comm)
        self.r_w = fem.form(ufl.derivative(response, w, dw))
        self.admissible = admissible or (lambda: (True, ""))
        # scene quantities added to a failure's diagnosis (e.g. the smallest det F)
        self.diagnostics = diagnostics or dict
