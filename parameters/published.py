"""Every number the seeds publish that the project compares with, in one dependency-free module.

Specimens are inputs (the runs use them); everything else is the authors' claim, kept only to be
drawn beside what the code computes — no default is tuned to any of them. Figures import these
from here rather than from the scene modules, so that drawing a figure loads no dolfinx.

Units as in the sources: lengths mm, pressures kPa (thesis); SI for the experiment; the paper's
times in its unit γ = R_I √(ρ/μ0) unless suffixed `_s`.
"""

from __future__ import annotations

# --- the thesis (soft elliptical domes) -----------------------------------------------------------

# Its specimens (Table 6.1) and its mesh-study specimen (B.1); lengths in mm, angle in °.
SPECIMENS = {
    "B18": {"A": 22.0, "B": 18.0, "t": 3.5, "theta": 65.0},
    "B22": {"A": 22.0, "B": 22.0, "t": 3.5, "theta": 65.0},
    "B26": {"A": 22.0, "B": 26.0, "t": 3.5, "theta": 65.0},
}
MESH_STUDY_SPECIMEN = {"A": 22.0, "B": 18.0, "t": 2.5, "theta": 65.0}

# Its material (§6.2): E = 0.144 MPa, ν = 0.5, i.e. an initial shear modulus μ0 = E / (2(1 + ν)).
THESIS_MU0_PA = 48e3
THESIS_NU = 0.5

# Its simulated critical pressures (Table 6.2), kPa.
THESIS_P_CR_KPA = {"B18": 2.525, "B22": 4.069, "B26": 5.139}

# Reported by the thesis (kPa unless stated): Tables 6.2–6.7, 6.5 and eq. 6.4–6.5.
THESIS = {
    "simulated": THESIS_P_CR_KPA,
    "measured_volume": {"B18": 2.375, "B22": 3.921, "B26": 4.078},
    "measured_pressure": {"B18": 3.087, "B22": 4.832, "B26": 6.786},
    "analytical": {"B18": 11.639, "B22": 14.576, "B26": 16.625},
    "empirical": {"B18": 2.375, "B22": 3.921, "B26": 5.303},
    "equivalent_circle": {"B18": (24.62, 50.92), "B22": (22.0, 65.0), "B26": (20.60, 83.42)},  # (R mm, θ_ic °)
    "C1_C2_Pa": (179538.0, 188.589),
}

# --- the paper (microbubble collapse, the opened spherical shell) ---------------------------------

PAPER = {
    "t_star_polar": 0.0096,        # §15 and the conclusion, default shell
    "t_star_radial": 0.09,         # §15, Fig 15 discussion
    "mass_error_forward": 0.006,   # Fig 9 discussion ("0.6 %")
    "dimensional_t_star_s": 3.2e-7,
    "experiment_t_star_s": 7.4e-7,  # Müller's smectic bubble [7]
    "fig8_rim_thickness_end": 0.0188,  # read off Fig 8's axis at p̂ = 0.0002
}

# §16: the experiment the paper compares with (SI).
EXPERIMENT = {"rho_kg_m3": 1100.0, "mu0_Pa": 20e6, "nu": 0.49, "R_I_m": 4.5e-3, "thickness_m": 1460e-9}
