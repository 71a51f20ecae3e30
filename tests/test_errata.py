"""Each entry of docs/errata.md, shown by computation (see that file for the discussion)."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

import chainsat
from chainsat.dynamics import paper

PRINTED_TABLE1_CYCLES_PER_ORBIT = np.array([0.24520, 0.92296, 1.23010, 1.30140, 1.45830])


def test_E1_printed_frequencies_do_not_follow_from_table1(table1):
    """Two routes agree with each other and not with the printed frequencies (Sec. VI)."""
    res = chainsat.linearize(table1).modes()
    M57, K57 = paper.linear_model_57(table1.arrays)  # route 1, literally
    route1 = np.sqrt(sla.eigh(K57, M57, eigvals_only=True)) / table1.orbit.rate
    np.testing.assert_allclose(res.cycles_per_orbit, route1, rtol=1e-12)
    assert np.all(np.abs(res.cycles_per_orbit - PRINTED_TABLE1_CYCLES_PER_ORBIT) > 0.3)
    # Without any eigen-solver: K - (w^2/3) M is positive definite (Cholesky succeeds) for the
    # largest printed w, so every mode of Table 1 lies above all five printed frequencies.
    w_max = PRINTED_TABLE1_CYCLES_PER_ORBIT.max()
    np.linalg.cholesky(K57 / (3 * table1.orbit.rate**2) - w_max**2 / 3 * M57)


def test_E1_lowest_mode_is_the_main_body_not_B1(table1):
    """The paper ties omega_1 to B1 and omega_5 to B0; the energy shares say otherwise."""
    res = chainsat.linearize(table1).modes()
    assert res.dominant_body(0) == "B0" and res.energy_share[0, 0] > 0.9
    assert res.dominant_body(4) != "B0"


def test_E2_two_body_stiffness_eq59():
    """Eq. (59)'s K00 and K01 = K11 disagree with Eq. (55) for the same two-body chain."""
    m0, m1, l0, c1 = 300.0, 30.0, 0.75, 0.75
    I0, I1 = (1000.0, 10000.0, 12000.0), (100.0, 1000.0, 1200.0)
    from tests.strategies import make_chain

    sc = make_chain([m0, m1], [I0, I1], [(l0, 0.0), (0.0, 0.0)], [(0.0, 0.0), (c1, 0.0)])
    K55 = paper.stiffness_K(sc.arrays)
    _, K59 = paper.two_body_eq59(m0, m1, l0, c1, I0, I1)
    red = m0 * m1 / (m0 + m1)
    assert np.isclose(K55[0, 0] - K59[0, 0], red * (l0 + c1) * c1, rtol=1e-12)
    assert np.isclose(K55[0, 1] - K59[0, 1], red * (l0 + c1) * c1, rtol=1e-12)
    assert np.isclose(K55[1, 1] - K59[1, 1], red * (l0 + c1) * c1, rtol=1e-12)
    M57, _ = paper.linear_model_57(sc.arrays)
    M59, _ = paper.two_body_eq59(m0, m1, l0, c1, I0, I1)
    np.testing.assert_allclose(M57, M59, rtol=1e-13)  # the printed mass matrix is right


def test_E3_table1_inertias_violate_triangle_inequality(table1):
    for body in table1.bodies:
        i11, i22, i33 = np.diag(np.array(body.inertia))
        assert i11 + i22 < i33


def test_E4_eq56a_needs_the_primed_inertia(table1):
    """Eq. (56a) prints I^33 (unprimed); the B0 row of the mass matrix is I'^33 (Eq. 46)."""
    A = table1.arrays
    g = paper.geometry(A, np.zeros(A.n))
    lin = chainsat.linearize(table1)
    np.testing.assert_allclose(lin.M[0], paper.inertia_33_prime(A, g)[0], rtol=1e-13)
    assert np.max(np.abs(paper.inertia_33(A, g)[0] - lin.M[0])) > 100.0
