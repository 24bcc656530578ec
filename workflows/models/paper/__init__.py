"""Scene U: the paper's own asymptotic model of an opened spherical shell, re-implemented
(Cowley, Mulholland, Stewart & Gachagan, §8–§16; the readings of its garbled equations are in
`run`'s docstring and in results/unfolding/paper_model/summary.json).

- `shell`: the shell and the closed forms of the forward picture (g, b, a, the rim condition);
- `forward`: the amplitude c2 from the mass balance, by quadrature, and the forward state;
- `collapse`: the radial oscillation and the polar finite-difference problem;
- `rows`: the rows of the paper's figures, the sweeps, the grid study;
- `readings`: every interpretation, in words, with the numbers it gives;
- `run`: the command line, `python -m workflows.models.paper`.

The model's functions are importable from here (`from workflows.models import paper as pm`).
"""

from workflows.models.paper.collapse import (PolarCollapse, PolarGrid, collapse_mass, collapse_quadrature,
                                             hadamard_amplification, integrate_polar, omega_radial,
                                             polar_acceleration, polar_grid, polar_initial_u, polar_time_step,
                                             radial_rim, rim_oscillator_estimate, t_star_polar, t_star_radial,
                                             t_stars_polar)
from workflows.models.paper.forward import (AngularFields, ForwardState, Quadrature, c2_linearised, dilatation,
                                            forward_quadrature, forward_state, jacobians, lagrangian_mass_best,
                                            mass_ratios, solve_c2)
from workflows.models.paper.run import build_parser, identity_for, main, plan
from workflows.models.paper.shell import (C1_OVER_C2, C1_OVER_C2_PRINTED_129, READINGS, Y_CHOICES, PaperShell,
                                          angular_b, angular_d2g, angular_dg, angular_g, bc127_residual, det_M,
                                          double_root_K, indicial_roots, radial_alpha)

__all__ = ["AngularFields", "C1_OVER_C2", "C1_OVER_C2_PRINTED_129", "ForwardState", "PaperShell", "PolarCollapse",
           "PolarGrid", "Quadrature", "READINGS", "Y_CHOICES", "angular_b", "angular_d2g", "angular_dg", "angular_g",
           "bc127_residual", "build_parser", "c2_linearised", "collapse_mass", "collapse_quadrature", "det_M",
           "dilatation", "double_root_K", "forward_quadrature", "forward_state", "hadamard_amplification",
           "identity_for", "indicial_roots", "integrate_polar", "jacobians", "lagrangian_mass_best", "main",
           "mass_ratios", "omega_radial", "plan", "polar_acceleration", "polar_grid", "polar_initial_u",
           "polar_time_step", "radial_alpha", "radial_rim", "rim_oscillator_estimate", "solve_c2", "t_star_polar",
           "t_star_radial", "t_stars_polar"]
