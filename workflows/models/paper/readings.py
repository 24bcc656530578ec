"""Every interpretation of a garbled equation, in plain words with the numbers this run
produced (summary.json's `readings`)."""

from __future__ import annotations

from parameters.published import PAPER
from workflows.models.paper.shell import PaperShell, READINGS


def _grid_list(values: dict, fmt: str = ".5f") -> str:
    return ", ".join(f"N={k}: {v:{fmt}}" for k, v in values.items())


def readings(shell: PaperShell, s: dict) -> dict:
    """Plain-English notes on every interpretation, with the numbers this run produced."""
    tp = s["t_star_polar_detail"]
    had = tp["hadamard_amplification"]
    dim = s["dimensional"]
    mdet = s["mass_error_forward_detail"]
    lagr = mdet["lagrangian_reading_of_131"]
    p129 = s["printed_129"]
    rt = s["radial_terms_rim"]
    od = s["omega_radial_detail"]
    linear_best = s["t_star_polar_linear"]
    growth = {r: ", ".join(f"{had[r][k]:.3g}" for k in ("100", "200", "400", "800")) for r in READINGS}
    fig8 = PAPER["fig8_rim_thickness_end"]
    return {
        "eq118_g": (
            "g(Θ) = (cos Θ_s − cos Θ)/(2β sin Θ) from g' + g cot Θ = 1/(2β), g(Θ_s) = 0 (the printed (118) "
            "−cot Θ/(2β) + cos Θ_s csc Θ/(2β) is the same); g = 0 in the cap Θ < Θ_s. It also satisfies "
            "(113) g'' + g' cot Θ − g csc² Θ = 0."),
        "eq122_b": (
            f"b'' + b' cot Θ − K b = 0, b(Θ_s) = 1, b'(Θ_s) = 0, K = 9β/2 = {shell.K:g}, integrated "
            f"numerically (DOP853); b(Θ_op) = {s['b_rim']:.4e}: the radial field is a rim boundary layer of "
            "width ~1/√K; b = 1, g = 0 in the cap."),
        "eq124_125": (
            "s² + s + (K − 4β)/(2β) = 0 (a = Y^s in the radial half of (121)); its discriminant "
            "(9β − 2K)/β vanishes at K = 9β/2 (double root s = −1/2)."),
        "fig2_detM": (
            "det of [(2 + s_i) Y_j^(s_i − 1)], j = I, O, columns (s₋, s₊); for Y_I = 1 it is "
            "(K/(2β))(Y_O^(s₊−1) − Y_O^(s₋−1)): zero at K = 0 and 9β/2, positive between (max "
            f"{s['det_M_max']:.4f}; Fig 2's axis 0.01–0.05), imaginary beyond 9β/2 (det_M_imag)."),
        "eq128_129_a": (
            "a = c2 Y^(−1/2)(log Y − 2/3): (127) 2a/Y + a' = 0 at Y_I = 1 forces c1 = −2c2/3, and this a "
            "gives (152) and (154) exactly. The printed (129) c1 = −c2/3 violates (127) at Y_I (residual "
            f"{p129['bc127_residual_Y_I']:.3f} c2) and, through (131), gives a rim thickness "
            f"{p129['rim_thickness']:.6f} (Fig 8: ≈ {fig8}); used −2/3. (127) cannot also hold at Y_O (one "
            f"constant left): residual {s['bc127_residual_Y_O']:.4f} c2 there."),
        "eq130_131_c2": (
            "(131) V_ref = ∫ dV_current/J: with dV_current = J dV_ref it is an identity (any c2); with J the "
            "linearised (74) it is O(ε²) with no real root (the best m/m0 − 1 over c2 is "
            f"{-lagr['min_mass_deficit']:.3e}, at c2 = {lagr['c2_at_best']:.3e}, i.e. c2 ≈ 0: trivial). "
            "Used: the integral over the reference coordinates, (1/V_ref)∫ dV_ref/J_lin = 1 (mean density "
            f"unchanged), solved numerically: c2 = {s['c2']:.6e} (first order {s['c2_linearised']:.6e}); "
            f"ε c2 b(Θ_op) = {s['eps_c2_b_rim']:.5f}, rim thickness {s['rim_thickness']:.6f} "
            f"(Fig 8: ≈ {fig8}), y(Y_I, Θ_op) − 1 = {s['radial_displacement_rim']['inner']:.5f}."),
        "fig9_mass": (
            "m/m0 as ∫ (ρ_ref/J_lin) dV_current with the exact (66) Jacobian: error "
            f"{mdet['current_element']:.3e} (∝ p̂²); by the (131) measure {mdet['reference_element']:.1e} "
            "(zero by construction). The paper's 0.6 % is reproduced by neither; the largest local "
            f"mismatch, J_exact/J_lin = {mdet['rim_local_J_exact_over_J_lin']:.5f} at the rim, is of its "
            "order, so the paper may have used a local or differently weighted measure."),
        "eq112_fig3": (
            f"the radial terms ε[(4β + 2)f/Y + 2β f_Y] at Θ_op run from {rt['Y_I']:.4f} (Y_I) to "
            f"{rt['Y_O']:.4f} (Y_O), like Fig 3's 0.02–0.06; but (111) requires τ̂_θθ = p̂, and they are "
            f"{rt['over_p_hat_Y_I']:.0f} p̂ at Y_I, so Fig 3 does not justify dropping them (§11)."),
        "eq139_sign": (
            "(139) read as j_tt = μ_r(−4βj + 4βY j_Y − cot Θ j_Θ − j_ΘΘ − 2βY² j_YY): the first two terms "
            "of (120) with flipped signs (the paper's 'compression')."),
        "eq148_155_omega": (
            "T = cos ωt, T'' = −ω²T, with (149) gives ω² = 8βμ_r(1 − Y a'/a); the printed (150) "
            "μ_r(8βY a'/a − 8β) has the opposite sign (ω² < 0). (154) Y a'/a ≈ −2 − 9(Y−1)/4 gives (155) "
            f"ω² = 8βμ_r(3 + 9(Y − 1)/4). At Y_I (exact): ω = {s['omega_radial']:.4f}; at Y_O "
            f"{od['Y_O']:.4f} (linearised {od['Y_O_linearised_154']:.4f}). ω depends on Y, so "
            "j = A(Y)B(Θ)T(t) is only approximately separable; used ω(Y_I)."),
        "t_star_radial": (
            f"first zero of cos ωt̂: t̂* = π/(2ω) = {s['t_star_radial']:.5f}; the paper's ≈ 0.09 needs "
            f"ω = {od['omega_for_paper_t_star']:.2f} (ω² ≈ 12βμ_r, half of 24βμ_r). Fig 15's time axis "
            "(0–0.07) fits 0.065."),
        "eq164_165_printed": (
            "Y² h_tt = μ_r(−2β|h''| − 2β|h' cot Θ| − 2β h csc² Θ) as (164) prints it ((165) drops 2β and "
            "the prime of the middle term). Where h'' > 0 it is a backward wave equation, ill-posed: a "
            f"grid-scale perturbation grows by {growth['printed']} at N = 100, 200, 400, 800 by "
            f"t̂ = {had['t_probe']:.4g} (linear reading: {growth['linear']}). Its t̂* falls without limit "
            f"under refinement: {_grid_list(tp['printed']['by_grid'])}; the paper's {PAPER['t_star_polar']} "
            f"is a coarse-grid value (nearest at N = {tp['printed']['grid_nearest_paper']}). The rim's "
            f"initial deceleration alone gives π/2·√(g/|h_tt|) = {tp['rim_oscillator_estimate']:.5f}. "
            f"'t_star_polar' = {s['t_star_polar']:.5f} is this reading on the default grid "
            f"N = {tp['n_theta_default']} (grid-dependent; fig10_polar_collapse.csv)."),
        "eq165_linear": (
            "the restoring linear reading Y² h_tt = 2βμ_r(h'' + h' cot Θ − h csc² Θ) (the forward operator "
            "(113); g is its static state under the load, which (166) releases) converges: "
            f"{_grid_list(tp['linear']['by_grid'])}; extrapolated {linear_best:.5f}, "
            f"{linear_best / PAPER['t_star_polar']:.0f}× the paper's value ('t_star_polar_linear')."),
        "Y_in_Y2": (
            f"Y in Y² h_tt: '{tp['y_choice']}' (default the mid-surface (Y_I + Y_O)/2), the only place the "
            "thickness enters the polar model (Fig 13 needs a thickness-dependent Y); t̂* ∝ Y: "
            + "; ".join(f"{r}: " + ", ".join(f"{c} {v:.5f}" for c, v in tp["y_sensitivity"][r].items())
                        for r in READINGS) + "."),
        "figs11_13_scaling": (
            "in both readings the amplitude of g scales out and t̂* = Y/√(2βμ_r) F(Θ_s, Θ_op): Fig 11 "
            "∝ μ_r^(−1/2), Fig 12 ∝ β(ν)^(−1/2) (t̂*(0.495)/t̂*(0.49) = "
            f"{tp['nu_ratio_0495_049']:.3f}), Fig 13 ∝ Y."),
        "polar_discretisation": (
            "method of lines in u = h sin Θ on a uniform grid (u smooth; (166) is u' = 0, a ghost node), "
            f"central differences, velocity Verlet at {tp['cfl']} of the Gershgorin stability limit; "
            "halving dt changes t̂* by "
            + ", ".join(f"{r} {v:.1e}" for r, v in tp["relative_change_halving_dt"].items())
            + ". The zero of h(Θ_op) is interpolated linearly between steps."),
        "eq168_initial_data": (
            "h(Θ, 0) = g satisfies g' + g cot Θ_op = 1/(2β), not (166): the jump is the released load, a "
            "boundary impulse at t̂ = 0+."),
        "fig14_mass": (
            "m/m0 along the collapse with f → f cos ωt̂ and g → h(Θ, t̂), measured as in Fig 9 (current "
            "element): "
            + "; ".join(f"{r} {v[0]:.8f}–{v[1]:.8f}" for r, v in tp["mass_collapse_range"].items()) + "."),
        "dimensional": (
            f"γ = R_I√(ρ/μ0) = {dim['gamma_s']:.4e} s; the paper's 3.2e−7 s is {PAPER['t_star_polar']} γ = "
            f"{dim['paper_t_hat_times_gamma_s']:.3e} s (R_I = 4.5 mm read as the radius). With the "
            f"experiment's thickness (Y_O = {dim['Y_O']:.6f}), N = {dim['n_theta']}: printed "
            f"{dim['paper_model_s']:.3e} s (grid-dependent), linear {dim['paper_model_linear_s']:.3e} s, "
            f"radial {dim['paper_model_radial_s']:.3e} s; measured {PAPER['experiment_t_star_s']} s."),
    }

