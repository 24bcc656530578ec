"""Property-based tests (hypothesis): parameter validation of the geometries, and the invariants
of every registered energy across random deformation gradients."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from forms.energies import REGISTRY, make_energy
from geometry.dome import DomeGeometry
from parameters import ParameterError
from scenes.shell import ShellParams
from forms.energies.probe import EnergyProbe
from tests.energy_eval import rotation
from tests.test_energies import SAMPLE_PARAMETERS

finite = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(A=st.floats(-5, 60, **finite).filter(lambda v: abs(v) > 1e-3),
       B=st.floats(-5, 60, **finite).filter(lambda v: abs(v) > 1e-3),
       t=st.floats(-1, 80, **finite).filter(lambda v: abs(v) > 1e-6), theta=st.floats(-20, 200, **finite))
def test_dome_geometry_is_valid_exactly_when_its_constraints_hold(A, B, t, theta):
    valid = A > 0 and B > 0 and 1e-4 * min(A, B) <= t < 2 * min(A, B) and 0 < theta < 180 and B / 50 <= A <= 50 * B
    try:
        g = DomeGeometry(A, B, t, theta)
    except ParameterError as exc:
        assert exc.name in ("A", "B", "t", "theta") and "allowed" in str(exc)
        if valid:  # the only other rejection: the base plane misses the inner surface
            assert exc.name == "theta"
        return
    assert valid
    assert 0 <= g.x_base_inner < g.x_base_outer
    assert abs(g.y_base) < B - t / 2 and g.height > 0
    # the base points lie on their ellipses
    for off, x in ((-t / 2, g.x_base_inner), (t / 2, g.x_base_outer)):
        assert (x / (A + off)) ** 2 + (g.y_base / (B + off)) ** 2 == pytest.approx(1.0, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(thickness=st.floats(-0.1, 0.5, **finite), theta_s=st.floats(-0.5, 3.5, **finite),
       theta_op=st.floats(-0.5, 3.5, **finite), nu=st.floats(-0.2, 0.7, **finite))
def test_shell_parameters_are_valid_exactly_when_their_constraints_hold(thickness, theta_s, theta_op, nu):
    valid = 1e-3 <= thickness <= 1.0 and 0 < theta_op < math.pi and 1e-3 <= theta_s < theta_op and 0 < nu < 0.5
    try:
        ShellParams(thickness=thickness, theta_s=theta_s, theta_op=theta_op, nu=nu)
    except ParameterError as exc:
        assert not valid and "allowed" in str(exc)
        return
    assert valid


_PROBES: dict = {}


def probe(name: str) -> EnergyProbe:
    if name not in _PROBES:
        _PROBES[name] = EnergyProbe(make_energy(name, **SAMPLE_PARAMETERS[name]))
    return _PROBES[name]


matrices = st.lists(st.floats(-0.35, 0.35, **finite), min_size=9, max_size=9).map(
    lambda v: np.eye(3) + np.array(v).reshape(3, 3))
axes = st.lists(st.floats(-1, 1, **finite), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


@pytest.mark.parametrize("name", sorted(REGISTRY))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(F=matrices, axis=axes, angle=st.floats(0, 2 * math.pi, **finite))
def test_energy_invariants_for_random_deformations(name, F, axis, angle):
    assume(np.linalg.det(F) > 0.4)
    p = probe(name)
    Q = rotation(axis, angle)
    W, P = p.W(F), p.P(F)
    assert np.isfinite(W) and np.all(np.isfinite(P))
    assert p.W(Q @ F) == pytest.approx(W, rel=1e-9, abs=1e-12)            # objectivity
    assert p.W(F @ Q) == pytest.approx(W, rel=1e-9, abs=1e-12)            # isotropy
    tau = P @ F.T                                                         # Kirchhoff stress is symmetric
    assert np.allclose(tau, tau.T, rtol=1e-8, atol=1e-9 * max(1.0, np.abs(tau).max()))
