"""Scene S: the dome geometry, its validation, and a small path through the snap."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq
import pytest
from mpi4py import MPI

from geometry.dome import DomeGeometry, DomeMarker, assembly_points, dome
from geometry.dome_shape import ring_theta_range
from parameters import ParameterError
from parameters.published import THESIS
from scenes.dome import DomeParams
from scenes.dome_path import critical_points, energy_released
from workflows.models.thesis import equivalent_circle, fit_empirical, empirical_x, zoelly
from workflows.snap_through import run


@pytest.mark.parametrize("kw, bad", [
    (dict(t=44.0), "t"), (dict(t=-1.0), "t"), (dict(theta=0.0), "theta"), (dict(theta=180.0), "theta"),
    (dict(theta=2.0), "theta"), (dict(A=0.0), "A"), (dict(B=float("inf")), "B"),
])
def test_impossible_domes_are_rejected_by_name(kw, bad):
    args = {"A": 22.0, "B": 22.0, "t": 3.5, "theta": 65.0, **kw}
    with pytest.raises(ParameterError) as info:
        DomeGeometry(**args)
    assert info.value.name == bad


def test_assembly_points_satisfy_the_thesis_relations():
    a = assembly_points(22.0, 18.0, 3.5, 65.0)
    P, t_o = a["points"], a["t_o"]
    g = DomeGeometry(22.0, 18.0, 3.5, 65.0)
    # contact of cap and dome at P6 (A.21): x6 of the outer ellipse = inner radius of the cap wall
    assert a["R_o"] - t_o / 2 == pytest.approx(P["P6"][0], rel=1e-12)
    assert P["P6"][1] == pytest.approx(g.y_base) and P["P7"][0] == pytest.approx(1.05 * P["P5"][0])
    assert P["P9"][0] ** 2 / (22 - 1.75) ** 2 + P["P9"][1] ** 2 / (18 - 1.75) ** 2 == pytest.approx(1.0)
    assert P["P2"][1] < P["P3"][1]
    with pytest.raises(ParameterError):
        assembly_points(22.0, 18.0, 3.5, 95.0)  # θ_i < θ_o = 90° violated


@pytest.mark.parametrize("B, upper", [(18.0, 90.0), (22.0, 90.0), (26.0, 78.83)])
def test_the_rings_opening_angles_are_where_its_assembly_can_be_built(B, upper):
    """ring_theta_range, which the ring's refusals of theta state, is the interval assembly_points
    takes: B = 26's cap reaches the dome's pole (y2 < y3) above 78.83°, the others' at θ_o = 90°."""
    lo, hi = ring_theta_range(22.0, B, 3.5)
    assert hi == pytest.approx(upper, abs=0.005) and lo < 65.0
    for theta in (lo + 1e-3, 65.0, hi - 1e-3):
        assembly_points(22.0, B, 3.5, theta)
    for theta in (lo - 1e-3, hi + 1e-3):
        with pytest.raises(ParameterError) as info:
            assembly_points(22.0, B, 3.5, theta)
        assert info.value.name in ("theta", "t")


def test_mesh_markers_and_curved_boundaries():
    d = dome(22.0, 26.0, 3.5, 65.0, n_thickness=1, n_meridian=12, corner_refinement=4.0, cell="triangle")
    import ufl
    from forms.functionals import assemble_global

    ds = ufl.Measure("ds", domain=d.mesh, subdomain_data=d.facet_tags)
    g = DomeGeometry(22.0, 26.0, 3.5, 65.0)
    base = assemble_global(1.0 * ds(int(DomeMarker.BASE)), d.mesh.comm)
    assert base == pytest.approx(g.x_base_outer - g.x_base_inner, rel=1e-10)
    # the outer surface of revolution: area from the FE mesh against a fine quadrature of the ellipse
    x = ufl.SpatialCoordinate(d.mesh)
    area = assemble_global(2 * math.pi * x[0] * ds(int(DomeMarker.OUTER)), d.mesh.comm)
    a, b = 22.0 + 1.75, 26.0 + 1.75
    phi = np.linspace(0, math.atan2(g.x_base_outer / a, g.y_base / b), 20001)
    xs, ys = a * np.sin(phi), b * np.cos(phi)
    exact = np.sum(2 * math.pi * 0.5 * (xs[1:] + xs[:-1]) * np.hypot(np.diff(xs), np.diff(ys)))
    assert area == pytest.approx(exact, rel=2e-4)  # degree-2 geometry on a coarse mesh


def test_thesis_tables_are_reproduced_by_its_own_models():
    """Table 6.5 (with the parametric angle, as its script), Table 6.6 with E = 3 × 0.144 MPa,
    the empirical constants (6.4) and the prediction (6.5)."""
    rows = {}
    for case, (R, th) in THESIS["equivalent_circle"].items():
        B = float(case[1:])
        c = equivalent_circle(22.0, B, 65.0, "parametric")
        assert c["R_mm"] == pytest.approx(R, abs=0.006) and c["theta_ic_deg"] == pytest.approx(th, abs=0.006)
        rows[case] = c
        assert zoelly(0.432e6, 3.5, c["R_mm"]) * 1e-3 == pytest.approx(THESIS["analytical"][case], rel=2e-3)
    x = {k: empirical_x(3.5, v["R_mm"], v["theta_ic_deg"]) for k, v in rows.items()}
    c1, c2 = fit_empirical(x["B18"], x["B22"], 2375.0, 3921.0)
    assert c1 == pytest.approx(179538.0, rel=1e-3) and c2 == pytest.approx(188.589, rel=1e-2)
    assert (c1 * x["B26"] + c2) * 1e-3 == pytest.approx(5.303, abs=2e-3)


@pytest.fixture(scope="module")
def small_path(tmp_path_factory):
    out = tmp_path_factory.mktemp("dome")
    p = DomeParams(B=22.0, n_thickness=1, n_meridian=12, corner_refinement=4.0)
    return run(p, MPI.COMM_WORLD, out, quiet=True, write_fields=False, checkpoint=False), out


def test_small_dome_snaps_at_the_converged_pressure(small_path):
    s, _ = small_path
    assert s["status"] == "complete"
    # converged P_cr of this specimen is 3.955 kPa (results/snap_through/mesh_study); the 1 × 12
    # mesh is within 0.2 % of it
    assert s["p_cr_kPa"] == pytest.approx(3.955, rel=2e-3)
    assert not s["snap_back"]
    assert 2.1 < s["p_min_after_snap_kPa"] < 2.3


def test_energy_release_integrates_the_area_above_the_path():
    """A path p(s) = cos s + c s, ΔV(s) = s, sampled every 0.7 with its tangents: the energy from
    its maximum to where p regains it is ∫ (P_cr − p) ds (quadrature of the closed form); Hermite
    steps make it exact to O(Δs⁴), where trapezoids on these samples are off by 0.8 %."""
    c = 0.08
    p, dp = (lambda x: np.cos(x) + c * x), (lambda x: -np.sin(x) + c)
    s_cr = brentq(dp, 0.0, 1.0)
    s_back = brentq(lambda x: p(x) - p(s_cr), 4.0, 7.0)
    exact = quad(lambda x: p(s_cr) - p(x), s_cr, s_back)[0]
    s = np.arange(0.0, 7.7, 0.7)
    rows = [{"s": x, "dV_ml": x, "p_kPa": p(x), "dV_ds_ml": 1.0, "dp_ds_kPa": dp(x)} for x in s]
    crit = {"p_cr_kPa": p(s_cr), "dV_cr_ml": s_cr, "s_cr": s_cr}
    e, complete = energy_released(rows, crit)
    assert complete and e == pytest.approx(exact, rel=1e-3)
    part, complete = energy_released(rows[:6], crit)        # ends at s = 3.5: a lower bound
    assert not complete and part == pytest.approx(quad(lambda x: p(s_cr) - p(x), s_cr, 3.5)[0], rel=1e-3)
    # a path stopped at a pole depth: the bound is cut where the depth (linear in s) reaches it,
    # inside the last step, not at the step's end (which would make it depend on the step)
    for r in rows:
        r["pole_depth"] = r["s"] / 10
    cut, complete = energy_released(rows[:6], crit, stop_depth=0.33)
    assert not complete and cut == pytest.approx(quad(lambda x: p(s_cr) - p(x), s_cr, 3.3)[0], rel=1e-3)
    assert critical_points([], 0.0)["p_cr_kPa"] is None
    # a located P_cr a hair before and below the interpolant's maximum (a fold solve's, not the
    # interpolant's): the interpolant dips under it at s_cr and climbs past it just after; that is
    # not the path regaining P_cr (it did once, for B = 22 on the sandwich ring: 1e-4 mJ "released")
    p_off, s_off = p(s_cr) - 2e-4, s_cr - 0.05
    back_off = brentq(lambda x: p(x) - p_off, 4.0, 7.0)
    e_off, complete = energy_released(rows, {"p_cr_kPa": p_off, "dV_cr_ml": s_off, "s_cr": s_off})
    assert complete and e_off == pytest.approx(quad(lambda x: p_off - p(x), s_off, back_off)[0], rel=1e-3)


@pytest.mark.mpi
def test_dome_in_parallel_gives_the_serial_numbers(tmp_path):
    p = DomeParams(B=22.0, n_thickness=1, n_meridian=12, corner_refinement=4.0, max_steps=20)
    par = run(p, MPI.COMM_WORLD, tmp_path / f"par{MPI.COMM_WORLD.rank}", quiet=True, write_fields=False,
              checkpoint=False)
    ser = run(p, MPI.COMM_SELF, tmp_path / f"ser{MPI.COMM_WORLD.rank}", quiet=True, write_fields=False,
              checkpoint=False)
    assert par["steps"] == ser["steps"] and par["p_cr_kPa"] is not None
    assert par["p_cr_kPa"] == pytest.approx(ser["p_cr_kPa"], rel=1e-8)
    assert par["dV_cr_ml"] == pytest.approx(ser["dV_cr_ml"], rel=1e-8)


@pytest.mark.parametrize("specimen, converged", [("B18", 2.6618), ("B26", 10.009)])
def test_the_other_specimens_snap_at_their_converged_pressures(specimen, converged, tmp_path):
    """Regression against the converged P_cr of results/snap_through/mesh_study/p_cr_table.md
    (finest default-family mesh): the coarse 1 × 12 mesh lies within 0.1 % of it, so a change of
    formulation, load or path following that moves P_cr by more than that fails here."""
    from scenes.dome import SPECIMENS

    p = DomeParams(**SPECIMENS[specimen], n_thickness=1, n_meridian=12)
    s = run(p, MPI.COMM_WORLD, tmp_path, quiet=True, write_fields=False, checkpoint=False)
    assert s["p_cr_kPa"] == pytest.approx(converged, rel=1e-3)
    assert s["snap_back"] == (specimen == "B26")
