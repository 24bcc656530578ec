"""Generic checks of every registered strain energy (a new energy is tested automatically),
and the specific identities between the laws."""

from __future__ import annotations

import math

import numpy as np
import pytest

from forms.energies import REGISTRY, make_energy
from forms.energies.probe import EnergyProbe
from parameters import ParameterError
from tests.energy_eval import random_F, rotation

# Non-trivial parameters for each energy, so that every term of every law is exercised.
SAMPLE_PARAMETERS = {
    "neo_hookean": {"mu": 1.3, "nu": 0.3},
    "neo_hookean_incompressible": {"mu": 1.3},
    "mooney_rivlin": {"c1": 0.4, "c2": 0.25},
    "ogden": {"mu": (0.9, 0.4), "alpha": (1.8, -2.5)},
    "gent": {"mu": 1.3, "Jm": 12.0},
    "neo_hookean_nearly_incompressible": {"mu": 1.3, "kappa_over_mu": 20.0},
    "mooney_rivlin_nearly_incompressible": {"c1": 0.4, "c2": 0.25, "kappa_over_mu": 20.0, "volumetric": "quadratic"},
    "ogden_nearly_incompressible": {"mu": (0.9, 0.4), "alpha": (1.8, -2.5), "kappa_over_mu": 20.0,
                                    "volumetric": "simo_taylor"},
    "gent_nearly_incompressible": {"mu": 1.3, "Jm": 12.0, "kappa_over_mu": 20.0},
}


def test_every_energy_has_sample_parameters():
    assert set(SAMPLE_PARAMETERS) == set(REGISTRY), "add sample parameters for a new energy here"


@pytest.fixture(scope="module", params=sorted(REGISTRY))
def energy(request):
    return make_energy(request.param, **SAMPLE_PARAMETERS[request.param])


@pytest.fixture(scope="module", params=[False, True], ids=["3d", "axisymmetric"])
def probe(request, energy):
    return energy, EnergyProbe(energy, axisymmetric=request.param), request.param


def test_reference_state_is_energy_and_stress_free(probe):
    energy, p, _ = probe
    assert abs(p.W(np.eye(3))) < 1e-12
    assert np.abs(p.P(np.eye(3))).max() < 1e-10 * energy.shear_modulus()


def test_objectivity(probe):
    energy, p, axisymmetric = probe
    rng = np.random.default_rng(1)
    for _ in range(5):
        F = random_F(rng, axisymmetric=axisymmetric)
        # Axisymmetric kinematics admit rotations in the meridional plane only (about e_θ).
        axis = [0, 0, 1] if axisymmetric else rng.normal(size=3)
        Q = rotation(axis, rng.uniform(0, 2 * np.pi))
        W = p.W(F)
        assert p.W(Q @ F) == pytest.approx(W, rel=1e-10, abs=1e-13)
        # and the stress rotates with it: P(QF) = Q P(F)
        np.testing.assert_allclose(p.P(Q @ F), Q @ p.P(F), rtol=1e-8, atol=1e-10)


def test_small_strain_shear_modulus(probe):
    energy, p, _ = probe
    g = 1e-5  # simple shear in the (1, 2) plane: isochoric, P_12 = μ γ + O(γ³)
    F = np.eye(3)
    F[0, 1] = g
    assert p.P(F)[0, 1] / g == pytest.approx(energy.shear_modulus(), rel=1e-6)


def test_small_strain_bulk_modulus(probe):
    energy, p, _ = probe
    if energy.incompressible:
        assert math.isinf(energy.bulk_modulus())
        return
    e = 1e-6  # uniform dilatation: mean stress = κ · (volume strain 3e) + O(e²)
    mean_stress = np.trace(p.P((1 + e) * np.eye(3))) / 3.0
    assert mean_stress / (3 * e) == pytest.approx(energy.bulk_modulus(), rel=1e-4)


def test_stress_matches_finite_differences_of_energy(probe):
    energy, p, axisymmetric = probe
    rng = np.random.default_rng(2)
    F = random_F(rng, axisymmetric=axisymmetric)
    P = p.P(F)
    h = 1e-6
    entries = [(0, 0), (0, 1), (1, 0), (1, 1), (2, 2)] if axisymmetric else [(i, j) for i in range(3) for j in range(3)]
    for i, j in entries:
        dF = np.zeros((3, 3))
        dF[i, j] = h
        fd = (p.W(F + dF) - p.W(F - dF)) / (2 * h)
        assert fd == pytest.approx(P[i, j], rel=1e-6, abs=1e-8)


def test_paper_stress_has_its_closed_form():
    """S = μF − μ J^(−2β) F^(−T) (the paper's eq. 16)."""
    mu, nu = 1.7, 0.49
    e = make_energy("neo_hookean", mu=mu, nu=nu)
    beta = nu / (1 - 2 * nu)
    assert e.beta == pytest.approx(beta)
    p = EnergyProbe(e)
    rng = np.random.default_rng(3)
    for _ in range(3):
        F = random_F(rng, size=0.2)
        J = np.linalg.det(F)
        expected = mu * F - mu * J ** (-2 * beta) * np.linalg.inv(F).T
        np.testing.assert_allclose(p.P(F), expected, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_one_term_ogden_with_alpha_2_is_neo_hookean(axisymmetric):
    rng = np.random.default_rng(4)
    og = EnergyProbe(make_energy("ogden", mu=(1.3,), alpha=(2.0,)), axisymmetric)
    nh = EnergyProbe(make_energy("neo_hookean_incompressible", mu=1.3), axisymmetric)
    for _ in range(3):
        F = random_F(rng, axisymmetric=axisymmetric)
        assert og.W(F) == pytest.approx(nh.W(F), rel=1e-10)
        np.testing.assert_allclose(og.P(F), nh.P(F), rtol=1e-8, atol=1e-10)


def test_mooney_rivlin_without_c2_is_neo_hookean():
    rng = np.random.default_rng(5)
    mr = EnergyProbe(make_energy("mooney_rivlin", c1=0.65, c2=0.0))
    nh = EnergyProbe(make_energy("neo_hookean_incompressible", mu=1.3))
    for _ in range(3):
        F = random_F(rng)
        assert mr.W(F) == pytest.approx(nh.W(F), rel=1e-12)


def test_stretches_are_exact_and_smooth_at_repeated_values():
    """Ogden through principal stretches: at F = I and at equibiaxial states the closed forms are
    degenerate; the energy must equal the eigen-decomposition value and the stress be finite."""
    e = make_energy("ogden", mu=(0.9, 0.4), alpha=(1.8, -2.5))

    def ogden_numpy(F):
        lam = np.sqrt(np.linalg.eigvalsh(F.T @ F))
        return sum(2 * m / a**2 * (np.sum(lam**a) - 3) for m, a in zip(e.mu, e.alpha))

    for axisymmetric in (False, True):
        probe = EnergyProbe(e, axisymmetric)
        c0 = sum(2 * m / a for m, a in zip(e.mu, e.alpha))  # probe stores W − c0 ln J
        for F in (np.diag([1.2, 1.2, 1 / 1.44]), np.diag([1.1, 0.9, 0.9]), np.diag([1.3, 1.3, 1.3])):
            J = np.linalg.det(F)
            assert probe.W(F) == pytest.approx(ogden_numpy(F) - c0 * np.log(J), rel=1e-9, abs=1e-12)
            assert np.all(np.isfinite(probe.P(F)))


@pytest.mark.parametrize("name, params, bad", [
    ("neo_hookean", {"mu": -1.0}, "mu"),
    ("neo_hookean", {"nu": 0.5}, "nu"),
    ("neo_hookean", {"nu": float("nan")}, "nu"),
    ("ogden", {"mu": (1.0, -2.0), "alpha": (2.0, 1.0)}, "mu"),
    ("ogden", {"mu": (1.0,), "alpha": (0.0,)}, "alpha[0]"),
    ("ogden", {"mu": (1.0,), "alpha": (2.0, 3.0)}, "alpha"),
    ("gent", {"Jm": 0.0}, "Jm"),
    ("neo_hookean_nearly_incompressible", {"volumetric": "cubic"}, "volumetric"),
    ("rubber", {}, "energy"),
])
def test_bad_parameters_are_rejected_with_their_name(name, params, bad):
    with pytest.raises(ParameterError) as info:
        make_energy(name, **params)
    assert info.value.name == bad
    assert "allowed" in str(info.value)


# --- the way the scenes build an energy ----------------------------------------------------
def scene_parameters(name: str) -> dict:
    """SAMPLE_PARAMETERS as a scene passes them: a law with one scalar modulus gets it from the
    scene only (the modulus is dropped); several moduli are passed as weights."""
    cls = REGISTRY[name]
    stress = cls.stress_parameters()
    params = dict(SAMPLE_PARAMETERS[name])
    if len(stress) == 1 and not isinstance(params.get(stress[0]), tuple):
        params.pop(stress[0], None)
    return params


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_energy_is_built_the_way_the_scenes_build_it(name):
    """make_energy(name, shear_modulus=μ, **parameters), as DomeParams and ShellParams do: the law
    has shear modulus μ, and its W is the shape's W scaled by one factor (W is linear in the
    parameters declared unit="stress"); the scenes' own validation builds it too."""
    from scenes.dome import DomeParams
    from scenes.shell import ShellParams

    params = scene_parameters(name)
    mu = 48e3
    scene = make_energy(name, shear_modulus=mu, **params)
    assert scene.shear_modulus() == pytest.approx(mu, rel=1e-12)
    shape = make_energy(name, **params)
    F = random_F(np.random.default_rng(7), size=0.15)
    ratio = mu / shape.shear_modulus()
    assert EnergyProbe(scene).W(F) == pytest.approx(ratio * EnergyProbe(shape).W(F), rel=1e-10), \
        f"{name}: W does not scale with the moduli: is every parameter that scales W declared unit='stress'?"
    DomeParams(energy=name, energy_params=params)
    if not REGISTRY[name].incompressible:
        nu = params.pop("nu", ShellParams.nu)
        shell = ShellParams(energy=name, energy_params=params, nu=nu)
        assert shell.make_energy().shear_modulus() == pytest.approx(shell.mu_r)


@pytest.mark.parametrize("name", sorted(n for n in REGISTRY if not REGISTRY[n].incompressible))
def test_every_compressible_energy_finds_the_opened_shells_forward_picture(name):
    """Scene U takes any registered compressible law: its static forward solve converges (a law
    whose residual floor defeats the solver's tolerances fails here, not in a user's run) and
    the rim moves toward the south pole."""
    from scenes.shell import ShellParams, ShellScene
    from workflows.unfolding import forward

    params = scene_parameters(name)
    nu = params.pop("nu", ShellParams.nu)
    scene = ShellScene(ShellParams(energy=name, energy_params=params, nu=nu, n_thickness=1, n_meridian=32,
                                   n_support=4))
    scene.rim_load.value = 1.0
    report = forward(scene)
    assert report["iterations"] <= 10 and scene.rim_meridional() > 0


def test_a_law_without_declared_moduli_cannot_be_used_by_a_scene():
    from dataclasses import dataclass

    from forms.energies.base import StrainEnergy, parameter
    from parameters import Range

    @dataclass(frozen=True)
    class Undeclared(StrainEnergy):
        name = "undeclared_test_law"
        mu: float = parameter(1.0, "shear modulus", Range.positive())     # unit="stress" forgotten

        def W(self, k):
            return self.mu / 2 * (k.I1 - 3)

        def shear_modulus(self):
            return self.mu

        def bulk_modulus(self):
            return math.inf

    with pytest.raises(ParameterError, match="unit=\"stress\""):
        Undeclared.from_shear_modulus(48e3)


@pytest.mark.parametrize("name, params, bad", [
    ("mooney_rivlin", {"c1": 20000.0}, "c1"),               # one of two moduli: ambiguous
    ("neo_hookean_incompressible", {"mu": 3.0}, "mu"),       # the scene's μ sets it
    ("neo_hookean", {"mu": [1.0, 2.0]}, "mu"),               # a list for a scalar
    ("ogden", {"alpha": [1.0, "x"]}, "alpha[1]"),
    ("ogden", {"alpha": {"a": 1}}, "alpha"),                 # a table for a list
])
def test_conflicting_or_ill_typed_scene_parameters_are_named(name, params, bad):
    with pytest.raises(ParameterError) as info:
        make_energy(name, shear_modulus=48e3, **params)
    assert info.value.name == bad


# A parameter the law does not have: the refusal lists only what the user may give in that scene
# (not a single modulus, which the scene's shear modulus sets, nor the shell's nu, set by --nu).
def _scene_params(scene: str):
    from examples.bulge_scene import BulgeParams
    from scenes.dome import DomeParams
    from scenes.shell import ShellParams

    return {"dome": DomeParams, "bulge": BulgeParams, "shell": ShellParams}[scene]


@pytest.mark.parametrize("scene, fields, bad, allowed", [
    ("shell", {"energy_params": {"c2": 0.2}}, "c2",
     "none: 'neo_hookean' takes its modulus mu from the scene's shear modulus (--mu-r) and nu from --nu"),
    ("bulge", {"energy_params": {"c1": 0.8}}, "c1",
     "none: 'neo_hookean_incompressible' takes its modulus mu from the scene's shear modulus (--mu)"),
    ("dome", {"energy_params": {"c1": 0.8}}, "c1",
     "none: 'neo_hookean_incompressible' takes its modulus mu from the scene's shear modulus (--mu)"),
    ("dome", {"energy": "neo_hookean", "energy_params": {"c1": 0.8}}, "c1",    # no --nu on the domes
     "a parameter of 'neo_hookean': nu; it takes its modulus mu from the scene's shear modulus (--mu)"),
    ("shell", {"energy": "neo_hookean_nearly_incompressible", "energy_params": {"nu": 0.3}}, "nu",
     "a parameter of 'neo_hookean_nearly_incompressible': kappa_over_mu, volumetric; it takes its modulus mu "
     "from the scene's shear modulus (--mu-r)"),
    ("shell", {"energy": "mooney_rivlin_nearly_incompressible", "energy_params": {"nu": 0.3}}, "nu",
     "a parameter of 'mooney_rivlin_nearly_incompressible': c1, c2, kappa_over_mu, volumetric"),   # weights
    ("bulge", {"energy_params": {"shear_modulus": 2.0}}, "shear_modulus",       # an argument's name: a key too
     "none: 'neo_hookean_incompressible' takes its modulus mu from the scene's shear modulus (--mu)"),
])
def test_a_parameter_the_law_lacks_is_refused_with_what_the_scene_lets_the_user_give(scene, fields, bad, allowed):
    with pytest.raises(ParameterError) as info:
        _scene_params(scene)(**fields)
    assert info.value.name == bad and info.value.allowed == allowed
    assert str(info.value).endswith(f"is invalid; allowed: {allowed}") and "\n" not in str(info.value)


def test_without_a_scene_every_parameter_of_the_law_is_listed():
    with pytest.raises(ParameterError) as info:
        make_energy("neo_hookean", c2=0.2)
    assert info.value.allowed == "a parameter of 'neo_hookean': mu, nu"
    with pytest.raises(ParameterError) as info:
        make_energy("neo_hookean_incompressible", shear_modulus=48e3, c1=0.8)     # no option named
    assert info.value.allowed == "none: 'neo_hookean_incompressible' takes its modulus mu from the scene's shear modulus"


@pytest.mark.parametrize("name, scene", [(n, s) for n in sorted(REGISTRY) for s in ("dome", "bulge", "shell")
                                         if s != "shell" or not REGISTRY[n].incompressible])   # U: compressible
def test_every_parameter_a_refusal_lists_is_taken_and_every_other_is_refused(name, scene):
    """Whatever the law and the scene: each parameter the refusal of an unknown one lists is taken
    by the scene (a modulus with the law's other moduli: they are weights, given together), and
    each one it leaves out is refused, the refusal saying what sets it."""
    import dataclasses

    cls, make = REGISTRY[name], _scene_params(scene)
    with pytest.raises(ParameterError) as info:
        make(energy=name, energy_params={"not_a_parameter": 1.0})
    allowed = info.value.allowed
    assert info.value.name == "not_a_parameter"
    listed = (allowed.partition(": ")[2].partition(";")[0].split(", ") if allowed.startswith("a parameter of ")
              else [])
    assert listed or allowed.startswith(f"none: '{name}' takes ")
    sample, stress = SAMPLE_PARAMETERS[name], cls.stress_parameters()
    for f in dataclasses.fields(cls):
        value = sample.get(f.name, f.default)
        given = {n: sample[n] for n in stress} if f.name in stress else {f.name: value}
        if f.name in listed:
            make(energy=name, energy_params=given)
        else:
            assert f"{f.name} from " in allowed
            with pytest.raises(ParameterError):
                make(energy=name, energy_params=given)


def test_a_scalar_is_one_term_of_a_per_term_parameter():
    e = make_energy("ogden", shear_modulus=48e3, alpha=2)
    assert e.alpha == (2.0,) and e.mu == (48e3,)
    e = make_energy("ogden", shear_modulus=48e3, alpha=(1.3, 5.0))
    assert e.mu == (24e3, 24e3)


def _readme_recipe() -> str:
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = text[text.index("## Adding a strain energy"):]
    return section[section.index("```python") + len("```python"):section.index("```", section.index("```python") + 9)]


def test_the_readme_recipe_makes_a_law_every_scene_can_use():
    """The README's energy, exactly as written, is built by the scenes and passes the generic
    checks at the scene's shear modulus."""
    from dataclasses import dataclass

    from forms.energies import base
    from forms.energies.base import StrainEnergy, parameter, register
    from parameters import Range
    from scenes.dome import DomeParams

    namespace = {"math": math, "dataclass": dataclass, "register": register, "StrainEnergy": StrainEnergy,
                 "parameter": parameter, "Range": Range}
    yours = base.REGISTRY.pop("my_law", None)    # a reader who followed the recipe has a my_law of their own
    try:
        exec(_readme_recipe(), namespace)
        law = make_energy("my_law", shear_modulus=48e3)
        assert law.shear_modulus() == pytest.approx(48e3)
        two = make_energy("my_law", shear_modulus=48e3, mu=1.0, c=0.2)
        assert two.c == pytest.approx(0.2 * 48e3)
        p = EnergyProbe(two)
        g = 1e-5
        F = np.eye(3)
        F[0, 1] = g
        assert p.P(F)[0, 1] / g == pytest.approx(48e3, rel=1e-6)
        DomeParams(energy="my_law", energy_params={"mu": 1.0, "c": 0.2})
    finally:
        base.REGISTRY.pop("my_law", None)
        if yours is not None:
            base.REGISTRY["my_law"] = yours


# --- the check a scene makes before it uses a law (forms.energies.checks) -----------------------
def _law(W, shear=lambda e: e.mu, bulk=lambda e: math.inf, incompressible=True, c_unit="1"):
    """A law written by hand (not registered): W(e, k), its declared moduli, a second parameter c."""
    from dataclasses import dataclass

    from forms.energies.base import StrainEnergy, parameter

    @dataclass(frozen=True)
    class Handwritten(StrainEnergy):
        name = "handwritten"
        mu: float = parameter(1.0, "shear modulus", unit="stress")
        c: float = parameter(0.0, "second coefficient", unit=c_unit)

        def W(self, k):
            return W(self, k)

        def shear_modulus(self):
            return shear(self)

        def bulk_modulus(self):
            return bulk(self)

    Handwritten.incompressible = incompressible
    return Handwritten


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_registered_law_passes_the_scenes_check(name):
    from forms.energies.checks import check_energy

    check_energy(make_energy(name, shear_modulus=48e3, **scene_parameters(name)))


def test_a_law_written_wrong_is_refused_with_what_was_measured():
    """Each defect a hand-written law can have that the solver would not report (or only as a
    diverging Newton): one ParameterError naming the energy and the measured value."""
    import ufl

    from forms.energies.checks import check_energy

    neo = lambda e, k: e.mu / 2 * (k.I1 - 3) + e.c * (k.I1 - 3) ** 2           # noqa: E731
    cases = {
        # compressible with no volumetric term: P(I) = μ I, a pre-stressed reference state
        "stress-free": _law(lambda e, k: e.mu / 2 * (k.I1 - 3), bulk=lambda e: e.mu, incompressible=False)(mu=48e3),
        "W(I) = 0": _law(lambda e, k: e.mu / 2 * (k.I1 - 3) + e.mu)(mu=48e3),
        # twice W's modulus declared: the scene would halve every pressure
        "small-strain shear modulus (W gives 48000, shear_modulus() says 96000)": _law(neo, shear=lambda e: 2 * e.mu)(mu=48e3),
        # c scales a term of W like a modulus but is declared dimensionless: μ does not scale it
        "linear in its moduli": _law(neo)(mu=48e3, c=0.2 * 48e3),
        "bulk modulus (W gives": _law(lambda e, k: e.mu / 2 * (k.I1 - 3 - 2 * ufl.ln(k.J)) + e.mu * (k.J - 1) ** 2,
                                      bulk=lambda e: 5 * e.mu, incompressible=False)(mu=48e3),
    }
    for measured, law in cases.items():
        with pytest.raises(ParameterError) as info:
            check_energy(law)
        assert info.value.name == "energy" and measured in str(info.value), (measured, str(info.value))
    # the same law written right passes: c declared a stress, scaled with μ
    check_energy(_law(neo, c_unit="stress")(mu=48e3, c=0.2 * 48e3))


def test_a_law_undefined_at_moderate_strain_is_refused_as_such_not_as_a_modulus_defect():
    """Gent with Jm = 0.2 has W = nan (a log of a negative number) at the check's 10 % strain,
    I1 − 3 = 0.208: the refusal says so, not that W is not linear in its moduli."""
    from forms.energies.checks import check_energy

    with pytest.raises(ParameterError) as info:
        check_energy(make_energy("gent", shear_modulus=48e3, Jm=0.2))
    assert "moderate strains" in str(info.value) and "I1 − 3 = 0.208" in str(info.value), str(info.value)
    assert "linear in its moduli" not in str(info.value)
