"""Physics as UFL only (no mesh code): kinematics, strain energies, formulations, loads, inertia."""
