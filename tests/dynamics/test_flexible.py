"""Flexible appendages in the linear model, against closed forms and the rigid chain.

References, each obtained here independently of the code under test:
- Euler-Bernoulli eigenvalues from their frequency equations solved with SciPy's brentq:
  clamped-free cosh x cos x = -1 (1.8751, 4.6941, 7.8548), pinned-free tan x = tanh x
  (3.9266, 7.0686), free-free cosh x cos x = 1 (4.7300, 7.8532).
- The modal momentum coefficients by quadrature of the shapes; their completeness (Hablani's
  identities: effective masses sum to the mass, effective inertias to the inertia about the
  hinge, m L^2 / 3 for the uniform beam).
- The same beam as a chain of rigid segments with hinge springs EI / dx (chainsat's rigid
  chain, an independent discretization).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import optimize

from chainsat.dynamics.flexible import (
    beam_shapes,
    cantilever_roots,
    flexible_linear_model,
    modal_data,
)
from chainsat.flex_modes import flexible_modes, modes_of
from chainsat.model import Beam, Body, Flex, Hinge, Orbit, Spacecraft

L, MASS, EI = 6.0, 30.0, 4.0e3
#: Orbit rate small enough that the gravity gradient is nothing beside the bending.
RATE = 1e-6


def _roots(f, n: int, lo: float = 0.5) -> np.ndarray:
    """The first n roots of f beyond lo, bracketed on a fine grid and polished by brentq."""
    x = np.linspace(lo, 40.0, 40001)
    y = f(x)
    idx = np.flatnonzero(np.sign(y[:-1]) != np.sign(y[1:]))[:n]
    return np.array([optimize.brentq(f, x[i], x[i + 1], xtol=1e-14) for i in idx])


def clamped_free(n):
    return _roots(lambda x: np.cosh(x) * np.cos(x) + 1.0, n)


def beam_ref_hz(bl: np.ndarray) -> np.ndarray:
    return bl**2 * np.sqrt(EI / (MASS / L * L**4)) / (2 * np.pi)


def wing_craft(hub_mass: float, hub_inertia: float, kind: str, modes: int,
               stiffness: float = 0.0) -> Spacecraft:
    wing = Body("wing", MASS, [MASS * L**2 / 12, 0.01, MASS * L**2 / 12], c=(0.0, L / 2, 0.0),
                parent="hub", flex=Flex(beam=Beam(L, EI, modes)))
    hub = Body("hub", hub_mass, [hub_inertia] * 3)
    hinge = Hinge(kind=kind, at=(0.0, 0.0, 0.0), stiffness=stiffness)
    return Spacecraft((hub, wing), (hinge,), Orbit("rate_rad_s", RATE))


def elastic_hz(sc: Spacecraft, hinges: str = "free") -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = flexible_modes(sc, hinges, warn=False)
    return res.frequencies_hz[np.array(res.labels) == "elastic"]


def test_cantilever_roots_match_the_frequency_equation():
    ref = clamped_free(8)
    assert np.allclose(cantilever_roots(8), ref, rtol=0, atol=1e-12)
    assert np.allclose(ref[:3], [1.8751, 4.6941, 7.8548], atol=5e-5)  # the textbook values


def test_shapes_are_mass_normalized_and_the_coefficients_are_their_integrals():
    beam = Beam(L, EI, 6)
    x, w = np.polynomial.legendre.leggauss(200)
    x, w = 0.5 * L * (x + 1.0), 0.5 * L * w
    phi = beam_shapes(beam, MASS, x)
    mu = MASS / L
    assert np.allclose((phi * w * mu) @ phi.T, np.eye(6), atol=1e-10)
    assert np.allclose(phi[:, 0] if x[0] == 0 else beam_shapes(beam, MASS, [0.0])[:, 0], 0.0,
                       atol=1e-12)
    body = Body("wing", MASS, [1, 1, 1], c=(0.0, L / 2, 0.0), flex=Flex(beam=beam))
    d = modal_data(body)
    # along c = t2 bending about t3: deflection along t3 x t2 = -t1, rotation about t3
    assert np.allclose(d.P[0], -(phi * w * mu).sum(axis=1), rtol=1e-10)
    assert np.allclose(d.H[2], (phi * w * mu * x).sum(axis=1), rtol=1e-10)
    assert np.allclose(d.P[1:], 0.0) and np.allclose(d.H[:2], 0.0)
    assert np.allclose(d.omega / (2 * np.pi), beam_ref_hz(clamped_free(6)), rtol=1e-12)


def test_effective_masses_and_inertias_sum_to_the_beam():
    """Hablani's identities: sum P_i^2 -> m and sum H_i^2 -> m L^2 / 3 as the modes are
    completed. What N modes leave out is the tail of the series, whose terms beyond the
    first few are 4 / (beta L)^2 and 4 L^2 / (beta L)^4 with beta L = (i - 1/2) pi to
    round-off: 4 / pi^2 polygamma(1, N + 1/2) of the mass (2.0 % at N = 20: a 1/N rate) and
    4 / (6 pi^4) polygamma(3, N + 1/2) of m L^2 (6e-6 of the inertia at N = 20: 1/N^3)."""
    from scipy.special import polygamma

    n = 20
    body = Body("wing", MASS, [1, 1, 1], c=(0.0, L / 2, 0.0),
                flex=Flex(beam=Beam(L, EI, n)))
    d = modal_data(body)
    mass = np.cumsum(d.P[0] ** 2)
    inertia = np.cumsum(d.H[2] ** 2)
    assert mass[0] / MASS == pytest.approx(0.6131, abs=1e-4)  # first mode: 61.3 % (textbook)
    assert np.all(np.diff(mass) > 0) and np.all(np.diff(inertia) > 0)
    tail_mass = 4.0 / np.pi**2 * polygamma(1, n + 0.5)
    tail_inertia = 4.0 / (6.0 * np.pi**4) * polygamma(3, n + 0.5) * L**2
    assert MASS - mass[-1] == pytest.approx(MASS * tail_mass, rel=1e-9)
    assert MASS * L**2 / 3 - inertia[-1] == pytest.approx(MASS * tail_inertia, rel=1e-6)
    assert 1.9e-2 < tail_mass < 2.1e-2 and tail_inertia / (L**2 / 3) < 1e-5


def test_heavy_hub_clamped_gives_the_cantilever():
    f = elastic_hz(wing_craft(1e9, 1e9, "fixed", 4))
    assert np.allclose(f[:3], beam_ref_hz(clamped_free(3)), rtol=1e-6)


def test_heavy_hub_free_hinge_gives_the_pinned_free_beam():
    ref = beam_ref_hz(_roots(lambda x: np.sin(x) - np.cos(x) * np.tanh(x), 2, lo=1.0))
    assert np.allclose(ref / beam_ref_hz(np.ones(1)), [3.9266**2, 7.0686**2], rtol=2e-5)
    f = elastic_hz(wing_craft(1e9, 1e9, "revolute", 10))
    assert np.allclose(f[:2], ref, rtol=2e-4)  # Ritz: from above, converging with the modes
    assert np.all(f[:2] >= ref * (1 - 1e-9))
    # locked, the same spacecraft is the cantilever again
    f_locked = elastic_hz(wing_craft(1e9, 1e9, "revolute", 4), hinges="locked")
    assert np.allclose(f_locked[:3], beam_ref_hz(clamped_free(3)), rtol=1e-6)


def test_weightless_hub_locked_hinge_gives_the_free_free_beam():
    """The composite mass centre constraint at work: the beam alone floats, free-free."""
    ref = beam_ref_hz(_roots(lambda x: np.cosh(x) * np.cos(x) - 1.0, 2, lo=1.0))
    assert np.allclose(ref / beam_ref_hz(np.ones(1)), [4.7300**2, 7.8532**2], rtol=2e-5)
    errors = []
    for modes in (4, 8):
        f = elastic_hz(wing_craft(1e-6, 1e-12, "fixed", modes))
        errors.append(f[:2] / ref - 1.0)
    assert np.all(np.array(errors) >= -1e-9)  # Ritz bound
    assert np.all(np.abs(errors[1]) < 3e-4)
    assert np.all(np.abs(errors[1]) < np.abs(errors[0]))


def _rigid_chain(n: int) -> Spacecraft:
    """The wing as n rigid segments on a heavy hub, hinge springs EI / dx at each joint."""
    dx = L / n
    m = MASS / n
    bodies = [Body("hub", 1e9, [1e9] * 3, l=(0.0, 0.0, 0.0))]
    hinges = []
    for k in range(n):
        bodies.append(Body(f"s{k}", m, [m * dx**2 / 12, 1e-3 * m * dx**2, m * dx**2 / 12],
                           l=(0.0, dx, 0.0), c=(0.0, dx / 2, 0.0)))
        # each joint stands for dx of the beam; the root for the half dx next to the clamp
        hinges.append(Hinge(stiffness=(2.0 if k == 0 else 1.0) * EI / dx))
    return Spacecraft(tuple(bodies), tuple(hinges), Orbit("rate_rad_s", RATE))


def test_rigid_chain_with_hinge_springs_converges_to_the_flexible_beam():
    """The rigid chain's first two bending frequencies approach the flexible model's as the
    segments shrink, the error falling as 1/N^2 (measured: f1 off by 2.8 %, 0.71 %, 0.18 %
    at N = 4, 8, 16, ratios 3.9 and 4.0). With EI/dx at the root too the chain is stiff by
    half a segment there and the error falls only as 1/N (20 %, 11 %, 5.9 %)."""
    flex = elastic_hz(wing_craft(1e9, 1e9, "fixed", 6))[:2]
    errors = []
    for n in (4, 8, 16):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = modes_of(flexible_linear_model(_rigid_chain(n), warn=False))
        f = res.frequencies_hz[res.frequencies_hz > 1e-3][:2]
        errors.append(np.abs(f / flex - 1.0))
    errors = np.array(errors)
    assert errors[-1, 0] < 2e-3 and errors[-1, 1] < 2e-2
    ratios = errors[:-1] / errors[1:]
    assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios


def test_result_views_and_locked_model():
    sc = wing_craft(800.0, 533.3, "revolute", 3, stiffness=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lin = flexible_linear_model(sc, warn=False)
    locked = lin.locked()
    assert "hinge" not in locked.groups and locked.n == lin.n - 1 and locked.hinges_locked
    # locking is holding the hinge coordinate at zero: the rows and columns removed
    keep = [i for i, g in enumerate(lin.groups) if g != "hinge"]
    assert np.array_equal(locked.M, lin.M[np.ix_(keep, keep)])
    res = modes_of(lin, "w")
    assert np.allclose(res.energy_share.sum(axis=1), 1.0)
    assert res.labels.count("elastic") == 3 and res.labels.count("hinge") == 1
    df = res.to_pandas()
    assert list(df["label"]) == res.labels and len(df) == len(res.labels)
    ds = res.to_xarray()
    assert ds["energy_share"].shape == (len(res.labels), 3)
    assert "FlexibleModes(w" in repr(res) and "<" in res._repr_html_()
    import matplotlib

    matplotlib.use("Agg")
    assert res.plot() is not None


def test_rigid_jacobians_are_relative_to_the_composite_mass_centre():
    """hybrid_matrices relies on it: the mass-weighted mass-centre Jacobians sum to zero."""
    from chainsat.dynamics.linearization import linearize_spatial

    sc = wing_craft(800.0, 533.3, "revolute", 2, stiffness=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lin = linearize_spatial(sc, warn=False)
    _, Jv = lin.body_jacobians
    m = np.array([b.mass for b in sc.bodies])
    assert np.allclose(np.einsum("k,kaj->aj", m, Jv), 0.0, atol=1e-12 * m.sum() * L)


def test_a_modal_file_of_the_beam_gives_the_beams_modes(tmp_path):
    """The modal-file route end to end: the generated beam's shapes at Gauss points (their
    mass matrix the quadrature weights times mu) written as an .npz, read back as modal data."""
    from chainsat.io import model_file as mf

    beam_sc = wing_craft(800.0, 533.3, "revolute", 3, stiffness=0.01)
    beam = beam_sc.bodies[1].flex.beam
    x, w = np.polynomial.legendre.leggauss(60)
    x, w = 0.5 * L * (x + 1.0), 0.5 * L * w
    phi = beam_shapes(beam, MASS, x).T  # (nodes, modes): deflection along -t1
    mass = np.diag(w * MASS / L)
    P = np.zeros((3, 3))
    H = np.zeros((3, 3))
    P[0] = -(w * MASS / L) @ phi
    H[2] = (w * MASS / L * x) @ phi
    np.savez(tmp_path / "wing.npz", shapes=phi, mass=mass, translation=P, rotation=H)
    doc = mf.to_dict(beam_sc)
    d = modal_data(beam_sc.bodies[1])
    doc["body"][1]["flex"] = {"frequencies_hz": list(d.omega / (2 * np.pi)),
                              "modal_file": "wing.npz"}
    text = mf.tomli_w.dumps(doc)
    (tmp_path / "m.toml").write_text(text)
    file_sc = mf.load(tmp_path / "m.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = flexible_modes(beam_sc, warn=False)
        b = flexible_modes(file_sc, warn=False)
    assert np.allclose(a.frequencies_hz, b.frequencies_hz, rtol=1e-9)


def test_the_nonlinear_equations_say_they_take_the_wings_as_rigid():
    from chainsat.dynamics.system import dynamics_of
    from chainsat.errors import RigidFlexWarning

    with pytest.warns(RigidFlexWarning, match="rigid in these equations"):
        dynamics_of(wing_craft(800.0, 533.3, "revolute", 2, stiffness=0.01))


def test_the_dropped_orbital_terms_are_of_order_omega_over_bending_squared():
    """A soft radial wing (first mode at 10 Omega on a 550 km orbit) on a heavy hub. The rigid
    chain of 16 segments carries every orbital-rate term of the bending (gravity-gradient
    stiffening of the beam in tension, Coriolis); the flexible model drops them. Between a
    vanishing orbit rate and 550 km the chain's first bending frequency rises by 1.8 % and
    the attitude mode moves by 1.4 % against the flexible model: both (Omega / omega_1)^2 =
    1 % times a coefficient of order one, as docs/flexible.md states."""
    orbit = Orbit("altitude_km", 550.0)
    ei = (10.0 * orbit.rate / 1.8751**2) ** 2 * MASS / L * L**4

    def craft(n, rate_orbit):
        hub = Body("hub", 1e6, [1e6] * 3)
        if n is None:
            wing = Body("wing", MASS, [0.01, MASS * L**2 / 12, MASS * L**2 / 12],
                        c=(L / 2, 0.0, 0.0), parent="hub", flex=Flex(beam=Beam(L, ei, 4)))
            return Spacecraft((hub, wing), (Hinge(kind="fixed", at=(0.0, 0.0, 0.0)),),
                              rate_orbit)
        dx, ms = L / n, MASS / n
        bodies = [hub] + [Body(f"s{k}", ms, [1e-3 * ms * dx**2, ms * dx**2 / 12,
                                              ms * dx**2 / 12], l=(dx, 0.0, 0.0),
                               c=(dx / 2, 0.0, 0.0)) for k in range(n)]
        hinges = [Hinge(stiffness=(2.0 if k == 0 else 1.0) * ei / dx) for k in range(n)]
        return Spacecraft(tuple(bodies), tuple(hinges), rate_orbit)

    def cycles(sc):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = modes_of(flexible_linear_model(sc, warn=False))
        f = res.frequencies_hz * 2 * np.pi / orbit.rate
        return f[f > 1e-3]

    still = Orbit("rate_rad_s", 1e-9)
    ratio = (orbit.rate / (2 * np.pi * beam_ref_hz(np.array([1.8751]))[0]
                           * np.sqrt(ei / EI))) ** 2
    assert ratio == pytest.approx(0.01, rel=1e-3)
    chain_still, chain = cycles(craft(16, still)), cycles(craft(16, orbit))
    flex_still, flex = cycles(craft(None, still)), cycles(craft(None, orbit))
    bend = lambda f: f[np.argmin(np.abs(f - 10.0))]  # noqa: E731
    # nothing orbital on eta: only the attitude coupling moves it (2e-9)
    assert bend(flex) == pytest.approx(bend(flex_still), rel=1e-7)
    stiffening = bend(chain) / bend(chain_still) - 1.0
    assert 0.5 * ratio < stiffening < 3.0 * ratio
    attitude = flex[0] / chain[0] - 1.0
    assert abs(attitude) < 3.0 * ratio
