"""Physics in UFL and what holds and measures it: kinematics, strain energies, formulations,
loads, inertia, Fourier harmonics; the solid (its spaces, state and measures) and functionals
that evaluate forms on it. Nothing here solves."""
