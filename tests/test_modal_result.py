"""One ModalResult for the planar chain and the three-dimensional model: the same fields,
views and verdict, checked against closed forms."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import chainsat
from chainsat.model import Body, Hinge, Orbit, Spacecraft
from tests.strategies import chains, make_chain


def _roll_yaw(I11, I22, I33) -> np.ndarray:
    """|s| of the roll-yaw quartic s^4 + b s^2 + c = 0 (cycles per orbit), ascending."""
    kr, ky = (I33 - I11) / I22, (I33 - I22) / I11
    s2 = np.roots([1.0, 1 + 3 * kr + kr * ky, 4 * kr * ky])
    return np.sort(np.sqrt(-np.real(s2)))


def test_planar_result_has_the_common_fields(table1):
    res = chainsat.linearize(table1).modes()
    n = table1.n_bodies
    assert not res.spatial and res.labels == ["pitch"] * n
    assert res.kinds == ["oscillatory"] * n and res.stable
    assert res.dof_names == [f"phi[{b}]" for b in table1.body_names]
    np.testing.assert_array_equal(res.complex_shapes, res.shapes)
    np.testing.assert_array_equal(res.growth, np.zeros(n))  # undamped: no decay, no growth
    ds = res.to_xarray()
    assert ds.sizes == {"mode": n, "body": n, "coordinate": n}
    np.testing.assert_array_equal(ds["shape_real"].values, ds["shape_relative"].values)
    assert list(ds["kind"].values) == res.kinds
    assert set(res.to_pandas().columns) >= {"kind", "label", "growth_per_rad"}


def test_planar_divergence_is_a_divergent_kind_with_the_closed_form_growth():
    # one body, I11 > I22: pitch phi'' = 3 (I11 - I22) / I33 phi per orbital angle squared
    sc = make_chain([100.0], [[900.0, 300.0, 1100.0]], [(0.0, 0.0)], [(0.0, 0.0)])
    with pytest.warns(chainsat.UnstableConfigurationWarning):
        res = chainsat.linearize(sc).modes()
    rate = np.sqrt(3.0 * (900.0 - 300.0) / 1100.0)
    assert res.kinds == ["divergent"] and res.unstable_modes == [0]
    assert res.growth_rate_per_orbit[0] == pytest.approx(rate, rel=1e-12)
    assert "UNSTABLE" in res.verdict() and "divergence" in res.verdict()
    assert f"{1 / (2 * np.pi * rate):.3g} orbits" in res.verdict()


def test_gyroscopically_held_modes_are_oscillatory():
    """x'' + G x' - k x = 0, G = [[0, -g], [g, 0]], stable iff g > 2 sqrt(k)."""
    for g, held in ((1.2, True), (0.8, False)):
        lin = chainsat.LinearModel(
            body_names=["a", "b"], omega=1.0, phi_eq=np.zeros(2), M=np.eye(2),
            C=np.zeros((2, 2)), G=np.array([[0.0, -g], [g, 0.0]]), K=-0.25 * np.eye(2),
            K_gravity=-0.25 * np.eye(2), B=np.eye(2))
        res = lin.modes()
        assert (res.unstable_modes == []) is held
        assert res.gyroscopically_stable is held
        if held:
            np.testing.assert_array_equal(res.growth_rate_per_orbit, 0.0)


@pytest.mark.parametrize("inertia", [(1.0, 2.0, 2.5), (400.0, 300.0, 600.0)])
def test_three_dimensional_single_body_against_the_quartic(inertia):
    I11, I22, I33 = inertia
    sc = Spacecraft((Body("B0", 10.0, inertia),), (), Orbit("altitude_km", 500.0))
    res = chainsat.linearize(sc, spatial=True, warn=False).modes()
    assert res.spatial and len(res.kinds) == 3
    roll_yaw = np.sort([f for f, lab in zip(res.damped_cycles_per_orbit, res.labels,
                                            strict=True) if lab == "roll-yaw"])
    np.testing.assert_allclose(roll_yaw, _roll_yaw(I11, I22, I33), rtol=1e-9)
    (k,) = [k for k, lab in enumerate(res.labels) if lab == "pitch"]
    kp = (I22 - I11) / I33  # pitch phi'' + 3 kp phi = 0
    if kp > 0:
        assert res.cycles_per_orbit[k] == pytest.approx(np.sqrt(3 * kp), rel=1e-9)
        assert res.stable and res.kinds[k] == "oscillatory"
    else:
        assert res.kinds[k] == "divergent" and res.unstable_modes == [k]
        assert res.growth_rate_per_orbit[k] == pytest.approx(np.sqrt(-3 * kp), rel=1e-9)


def test_three_dimensional_views_use_the_coordinates():
    sc = chainsat.load(chainsat.examples.path("boom_gimbal"))
    res = chainsat.linearize(sc).modes()
    n_dof = len(res.dof_names)
    assert n_dof != sc.n_bodies  # shapes are per coordinate, shares per body
    ds = res.to_xarray()
    assert ds.sizes == {"mode": n_dof, "body": sc.n_bodies, "coordinate": n_dof}
    np.testing.assert_allclose(ds["energy_share"].sum("body"), 1.0, rtol=1e-12)
    assert ds.attrs["three_dimensional"] == 1 and ds.attrs["verdict"] == res.verdict()
    df = res.to_pandas()
    assert list(df["label"]) == res.labels and len(df) == n_dof
    html = res._repr_html_()
    assert "roll-yaw" in html and res.verdict() in html
    assert "three-dimensional" in repr(res)


def test_damped_planar_mode_decays_at_zeta_wn():
    # the arm's hinge mode of a chain pinned by a huge B0: x'' + c x' + k x = 0
    sc = make_chain([1e6, 5.0], [[1e9, 2e9, 3e9], [1.0, 2.0, 2.5]],
                    [(1.0, 0.0), (0.0, 0.0)], [(0.0, 0.0), (0.5, 0.0)], omega=1e-3,
                    springs=[0.01], dampers=[0.001])
    lin = chainsat.linearize(sc)
    res = lin.modes()
    k = int(np.argmax(res.energy_share[:, 1]))
    m11, c11 = lin.M[1, 1], lin.C[1, 1]
    assert res.growth[k] == pytest.approx(-c11 / (2 * m11) / lin.omega, rel=1e-3)
    assert res.kinds[k] == "oscillatory" and res.stable


def test_three_dimensional_damped_hinge_mode_undamped_and_damped_frequencies():
    """A hinge about t1 (out of plane) with a spring and a damper, its inboard body pinned by
    a huge inertia: the mode is the oscillator m x'' + c x' + k x = 0 of the hinge
    coordinate, so cycles_per_orbit is sqrt(k/m) / Omega (undamped, as in the planar
    result) and damped_cycles_per_orbit sqrt(1 - zeta^2) of it."""
    hub = Body("B0", 1e6, (1e9, 2e9, 3e9), l=(1.0, 0.0, 0.0))
    arm = Body("B1", 5.0, (1.0, 2.0, 2.5), c=(0.5, 0.0, 0.0))
    hinge = chainsat.Hinge(0.01, 0.05, kind="revolute", axes=((1.0, 0.0, 0.0),))
    sc = Spacecraft((hub, arm), (hinge,), Orbit.from_rate(1e-3))
    lin = chainsat.linearize(sc, warn=False)
    assert lin.is_spatial
    res = lin.modes()
    j = lin.dof_names.index(next(d for d in lin.dof_names if d.startswith("q[")))
    k = int(np.argmax(res.energy_share[:, 1]))
    m, c, stiff = lin.M[j, j], lin.C[j, j], lin.K[j, j]
    wn, zeta = np.sqrt(stiff / m), c / (2 * np.sqrt(stiff * m))
    assert 0.1 < zeta < 0.9
    assert res.cycles_per_orbit[k] == pytest.approx(wn / lin.omega, rel=1e-4)
    assert res.damped_cycles_per_orbit[k] == pytest.approx(
        wn * np.sqrt(1 - zeta**2) / lin.omega, rel=1e-4)
    assert res.damping_ratio[k] == pytest.approx(zeta, rel=1e-4)


@settings(max_examples=20)
@given(chains(max_bodies=4, aligned=True), st.data())
def test_planar_modes_are_the_pitch_modes_of_the_three_dimensional_model(sc, data):
    """The planar chain is the special case: with springs and dampers on its hinges, its
    Eq. (57) modes (undamped K x = w^2 M x, damped from the quadratic problem) are the pitch
    modes of the three-dimensional linearization, frequency for frequency."""
    hinges = tuple(Hinge(data.draw(st.floats(0.0, 0.05)), data.draw(st.floats(0.0, 0.5)))
                   for _ in sc.hinges)
    sc = Spacecraft(sc.bodies, hinges, sc.orbit)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        planar = chainsat.linearize(sc).modes()
        spatial = chainsat.linearize(sc, spatial=True).modes()
    pitch = [k for k, lab in enumerate(spatial.labels) if lab == "pitch"]
    assert len(pitch) == sc.n_bodies
    scale = np.max(np.abs(planar.eigenvalues))
    np.testing.assert_allclose(np.sort(spatial.eigenvalues[pitch]),
                               np.sort(planar.eigenvalues), rtol=1e-6, atol=1e-9 * scale)
    assert planar.stable or not spatial.stable  # stable in 3-D: stable in pitch


@pytest.mark.parametrize("damping", [0.0, 0.5])
def test_pitch_and_roll_yaw_of_equal_frequency_keep_their_labels(damping):
    """Two bodies hinged at their common mass centre pitch independently at
    3 (I22 - I11) / I33 (closed form: 1 and 4/3 here) while a roll-yaw mode of the pair also
    sits at exactly 1; the degenerate pair must not mix pitch with roll-yaw, and with a heavy
    hinge damper the undamped values must still be the two pitch roots, one each."""
    bodies = (chainsat.Body("B0", 1.0, [[1, 0, 0], [0, 2, 0], [0, 0, 3]], (0, 0, 0), (0, 0, 0)),
              chainsat.Body("B1", 1.0, [[1, 0, 0], [0, 2, 0], [0, 0, 2.25]], (0, 0, 0),
                            (0, 0, 0)))
    sc = Spacecraft(bodies, (Hinge(0.0, damping),), chainsat.Orbit("rate_rad_s", 1e-3))
    res = chainsat.linearize(sc, spatial=True).modes()
    pitch = [k for k, lab in enumerate(res.labels) if lab == "pitch"]
    assert len(pitch) == 2
    np.testing.assert_allclose(np.sort(res.eigenvalues[pitch]), [1.0, 4.0 / 3.0], rtol=1e-9)


def test_a_body_with_equal_moments_is_neutral_in_pitch_planar_and_three_dimensional():
    """I11 = I22: no gravity-gradient torque in pitch (3 Omega^2 (I22 - I11) = 0), so the
    pitch mode is neutral, not gyroscopically held (G = 0 there); roll-yaw keeps the
    roots of its quartic. Neither stable nor gyroscopically stable."""
    I11, I33 = 2.0, 3.0
    sc = Spacecraft((Body("B0", 50.0, (I11, I11, I33)),), (), Orbit.from_rate(1e-3))
    for spatial in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", chainsat.ChainsatWarning)
            res = chainsat.linearize(sc, spatial=spatial, warn=False).modes()
        (k,) = [k for k, lab in enumerate(res.labels) if lab == "pitch"]
        assert res.kinds[k] == "neutral" and res.neutral_modes == [k]
        assert res.eigenvalues[k] == 0.0 and res.growth[k] == 0.0
        assert res.damped_cycles_per_orbit[k] == 0.0 and np.isnan(res.damping_ratio[k])
        assert not res.stable and not res.gyroscopically_stable and not res.unstable_modes
        assert res.stability == "neutral"
        assert res.verdict().startswith("neutral: no restoring torque in mode")
        assert "gyroscop" not in res.verdict() and "\n" not in res.verdict()
        assert "neutral" in repr(res)
        if spatial:
            others = [j for j in range(3) if j != k]
            assert [res.kinds[j] for j in others] == ["oscillatory"] * 2
            np.testing.assert_allclose(np.sort(res.damped_cycles_per_orbit[others]),
                                       _roll_yaw(I11, I11, I33), rtol=1e-9)


def test_three_free_bodies_are_neutral_in_batch_and_modes():
    """Three identical bodies with I11 = I22, hinged at their mass centres (l = c = 0): K = 0,
    every mode neutral, in chainsat.modes and in the batched route alike."""
    sc = make_chain([10.0] * 3, [[4.0, 4.0, 6.0]] * 3, [(0.0, 0.0)] * 3, [(0.0, 0.0)] * 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        res = chainsat.linearize(sc, warn=False).modes()
    assert res.kinds == ["neutral"] * 3 and res.stability == "neutral"
    assert not res.gyroscopically_stable and not res.stable
    got = chainsat.batch.quadratic_modes(chainsat.batch.BatchArrays.stack([sc.arrays]))
    assert list(got.kinds[0]) == ["neutral"] * 3 and got.verdict[0] == "neutral"
    assert not got.stable[0]


@pytest.mark.parametrize("spatial", [False, True])
def test_a_body_with_i22_below_i11_diverges_at_the_closed_form_rate(spatial):
    """phi'' = 3 (I11 - I22) / I33 phi per orbital angle squared: growth sqrt(3 (I11 - I22) /
    I33) per radian, in both routes (the neutral tolerance does not swallow it)."""
    I11, I22, I33 = 400.0, 300.0, 600.0
    sc = Spacecraft((Body("B0", 10.0, (I11, I22, I33)),), (), Orbit("altitude_km", 500.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        res = chainsat.linearize(sc, spatial=spatial, warn=False).modes()
    (k,) = [k for k, lab in enumerate(res.labels) if lab == "pitch"]
    assert res.kinds[k] == "divergent" and res.unstable_modes == [k]
    assert res.growth[k] == pytest.approx(np.sqrt(3 * (I11 - I22) / I33), rel=1e-9)
    assert res.stability == "divergence" and not res.neutral_modes


def test_html_tables_print_round_off_as_an_unsigned_zero():
    from chainsat.display import number

    assert number(-1e-17, ".4f") == "0.0000" and number(-0.5, ".4f") == "-0.5000"
    assert number(-2e-5, ".3e") == "-2.000e-05"  # shown digits: the sign is real
    # boom_gimbal's undamped modes have damping ratios of +-1e-16 (round-off)
    res = chainsat.linearize(chainsat.load(chainsat.examples.path("boom_gimbal"))).modes()
    assert np.max(np.abs(res.damping_ratio)) < 1e-12
    assert "-0.0000" not in res._repr_html_()
