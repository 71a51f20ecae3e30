"""Hablani's planar equations coded literally (route 1).

Every function transcribes one or more numbered equations of the paper, with its symbols and
index ranges (Eq. 1): p, q = 0..N; i = 0..N-1; n = 1..N. The code keeps the paper's selection
functions H1, H2 (Eq. 2) and its sums instead of vectorizing them, so that a reader can hold it
against the printed page. Where the printed equation disagrees with first principles, the
literal form is kept here and the disagreement is documented in ``docs/errata.md``;
corrected forms carry ``corrected`` in their names.

Angles are the relative angles phi_p (Eq. 47) in rad; Omega_p = dphi_p/dt in rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import ChainArrays


def H1(ell: int) -> int:
    """Selection function H1(l) = 1 if l >= 0 else 0 (Eq. 2).

    Parameters
    ----------
    ell : int

    Returns
    -------
    int
        0 or 1.
    """
    return 1 if ell >= 0 else 0


def H2(ell: int) -> int:
    """Selection function H2(l) = 0 if l >= 0 else 1 (Eq. 2).

    Parameters
    ----------
    ell : int

    Returns
    -------
    int
        0 or 1.
    """
    return 0 if ell >= 0 else 1


def _vec3(v2: np.ndarray) -> np.ndarray:
    return np.array([v2[0], v2[1], 0.0])


def rotation_tp(phi_0p: float) -> np.ndarray:
    """R_tp, body frame F_p to orbital frame F_t, for a rotation phi_0p about t3 (Eq. 48)."""
    cs, sn = np.cos(phi_0p), np.sin(phi_0p)
    return np.array([[cs, -sn, 0.0], [sn, cs, 0.0], [0.0, 0.0, 1.0]])


def absolute_angles(phi: np.ndarray) -> np.ndarray:
    """phi_0p = sum_q H1(p - q) phi_q (Eq. 47)."""
    n = len(phi)
    return np.array([sum(H1(p - q) * phi[q] for q in range(n)) for p in range(n)])


def skew(v: np.ndarray) -> np.ndarray:
    """The 3x3 matrix v~ with v~ w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class Geometry:
    """Attitude-dependent geometry of Eqs. (23), (49), (50) in the orbital frame F_t.

    Attributes
    ----------
    ell : (N+1, N+1, 3) array, ell[p, n] = l_pn (Eq. 49), zero where undefined (n = 0).
    c : (N+1, N+1, 3) array, c[p, n] = c_pn (Eq. 49).
    M : (N+1, N+1, 3) array, M[i, p] = M_ip (Eq. 50), for i = 0..N-1 (row N zero).
    mu : (N+1,) array, mu_i (Eq. 23), mu[N] = 0.
    R : (N+1, 3, 3) rotations R_tp (Eq. 48).
    """

    ell: np.ndarray
    c: np.ndarray
    M: np.ndarray
    mu: np.ndarray
    R: np.ndarray


def geometry(arrays: ChainArrays, phi: np.ndarray) -> Geometry:
    """l_pn, c_pn (Eq. 49), M_ip (Eq. 50) and mu_i (Eq. 23) at relative angles ``phi``.

    Parameters
    ----------
    arrays : ChainArrays
    phi : (N+1,) array
        Relative angles phi_p, rad (Eq. 47).

    Returns
    -------
    Geometry
        Vectors in orbital-frame components, m (M_ip in kg m).
    """
    N = arrays.n - 1
    phi0 = absolute_angles(phi)
    R = np.array([rotation_tp(a) for a in phi0])
    l_t = [R[i] @ _vec3(arrays.l[i]) for i in range(N + 1)]
    c_t = [R[n] @ _vec3(arrays.c[n]) for n in range(N + 1)]
    ell = np.zeros((N + 1, N + 1, 3))
    cpn = np.zeros((N + 1, N + 1, 3))
    for p in range(N + 1):
        for n in range(1, N + 1):
            ell[p, n] = sum((H1(i - p) * H2(i - n) * l_t[i] for i in range(N)), np.zeros(3))
            cpn[p, n] = ell[p, n] + H1(n - p) * c_t[n]
    M = np.zeros((N + 1, N + 1, 3))
    mu = np.zeros(N + 1)
    for i in range(N):
        mu[i] = sum(H2(i - n) * arrays.m[n] for n in range(1, N + 1))
        for p in range(N + 1):
            M[i, p] = -sum((H2(i - n) * arrays.m[n] * cpn[p, n] for n in range(1, N + 1)),
                           np.zeros(3))
    return Geometry(ell, cpn, M, mu, R)


def inertia_33(arrays: ChainArrays, g: Geometry) -> np.ndarray:
    """I_pq^33 (Eqs. 46b, 52): the (3,3) element of the dyadic I_pq in F_t.

    Parameters
    ----------
    arrays : ChainArrays
        The chain (masses, inertias, l_i, c_n in their body frames).
    g : Geometry
        From :func:`geometry` at the current attitude.

    Returns
    -------
    (N+1, N+1) array
        Indexed [p, q], kg m^2.
    """
    N = arrays.n - 1
    out = np.zeros((N + 1, N + 1))
    for p in range(N + 1):
        for q in range(N + 1):
            val = H1(-p) * H1(-q) * arrays.I33[0]
            for n in range(1, N + 1):
                val += H1(n - p) * H1(n - q) * arrays.I33[n]
                outer33 = g.c[p, n][2] * g.c[q, n][2]
                val += arrays.m[n] * (g.c[p, n] @ g.c[q, n] - outer33)
            out[p, q] = val
    return out


def inertia_33_prime(arrays: ChainArrays, g: Geometry) -> np.ndarray:
    """I'_pq^33 = I_pq^33 - (1/m) M_0p . M_0q (Eqs. 46a, 52): the mass matrix of Eq. (45).

    Parameters
    ----------
    arrays : ChainArrays
        The chain (masses, inertias, l_i, c_n in their body frames).
    g : Geometry
        From :func:`geometry` at the current attitude.

    Returns
    -------
    (N+1, N+1) array
        Indexed [p, q], kg m^2 (symmetric, Eq. 42).
    """
    m = arrays.m.sum()
    return inertia_33(arrays, g) - np.einsum("pa,qa->pq", g.M[0], g.M[0]) / m


def gyro_lambda(arrays: ChainArrays, g: Geometry) -> np.ndarray:
    """lambda_pq (Eq. 50), the t3 component, exactly as printed.

    lambda_pq = -sum_n m_n { H1(n-p) (H1(n-q) + 1) R_tn c~_n R_nt l_qn + 2 l~_pn c_qn }_3.

    Parameters
    ----------
    arrays : ChainArrays
    g : Geometry
        From :func:`geometry` at the current attitude.

    Returns
    -------
    (N+1, N+1) array
        Indexed [p, q], kg m^2.
    """
    N = arrays.n - 1
    out = np.zeros((N + 1, N + 1))
    for p in range(N + 1):
        for q in range(N + 1):
            acc = np.zeros(3)
            for n in range(1, N + 1):
                c_n_t = g.R[n] @ _vec3(arrays.c[n])
                term = H1(n - p) * (H1(n - q) + 1) * skew(c_n_t) @ g.ell[q, n]
                term = term + 2.0 * skew(g.ell[p, n]) @ g.c[q, n]
                acc += arrays.m[n] * term
            out[p, q] = -acc[2]
    return out


def gyro_lambda_prime(arrays: ChainArrays, g: Geometry) -> np.ndarray:
    """lambda'_qp = (2/m) M_0q^T [{M_0p}_2, -{M_0p}_1, 0]^T + lambda_qp (Eq. 51).

    Parameters
    ----------
    arrays : ChainArrays
        The chain (masses, inertias, l_i, c_n in their body frames).
    g : Geometry
        From :func:`geometry` at the current attitude.

    Returns
    -------
    (N+1, N+1) array
        Indexed [q, p], kg m^2; antisymmetric with zero diagonal (Eqs. 43-44).
    """
    N = arrays.n - 1
    m = arrays.m.sum()
    lam = gyro_lambda(arrays, g)
    out = np.zeros((N + 1, N + 1))
    for q in range(N + 1):
        for p in range(N + 1):
            rot = np.array([g.M[0, p][1], -g.M[0, p][0], 0.0])
            out[q, p] = 2.0 / m * (g.M[0, q] @ rot) + lam[q, p]
    return out


def inertia_12_0q(arrays: ChainArrays, g: Geometry, phi: np.ndarray) -> np.ndarray:
    """I_0q^12 (Eq. 52), for principal body axes (uses I^11 - I^22 of each body).

    I_0q^12 = H1(-q)(I_0^11 - I_0^22) s c(phi_00) + sum_n H1(n-q)(I_n^11 - I_n^22) s c(phi_0n)
              - sum_n m_n {c_0n}_1 {c_qn}_2.

    Parameters
    ----------
    arrays : ChainArrays
    g : Geometry
        From :func:`geometry` at ``phi``.
    phi : (N+1,) array
        Relative angles, rad.

    Returns
    -------
    (N+1,) array
        Indexed by q, kg m^2 (see errata E6 for products of inertia).
    """
    N = arrays.n - 1
    phi0 = absolute_angles(phi)
    d = arrays.Ip[:, 0, 0] - arrays.Ip[:, 1, 1]
    sc = np.sin(phi0) * np.cos(phi0)
    out = np.zeros(N + 1)
    for q in range(N + 1):
        val = H1(-q) * d[0] * sc[0]
        for n in range(1, N + 1):
            val += H1(n - q) * d[n] * sc[n]
            val -= arrays.m[n] * g.c[0, n][0] * g.c[q, n][1]
        out[q] = val
    return out


def inertia_12_0q_double_prime(arrays: ChainArrays, g: Geometry, phi: np.ndarray) -> np.ndarray:
    """I''_0q^12 = I_0q^12 + (1/m) {M_00}_1 {M_0q}_2 (Eq. 52).

    Parameters
    ----------
    arrays : ChainArrays
    g : Geometry
    phi : (N+1,) array
        Relative angles, rad.

    Returns
    -------
    (N+1,) array
        kg m^2; -3 Omega^2 I''_0q^12 is the gravity term of Eq. (45).
    """
    m = arrays.m.sum()
    return inertia_12_0q(arrays, g, phi) + g.M[0, 0][0] * g.M[0, :, 1] / m


def total_external_loads(arrays: ChainArrays, theta: np.ndarray, torque: np.ndarray,
                         force: np.ndarray) -> np.ndarray:
    """G_ET (Eq. 37) and G_ET^m (Eq. 39) with the external forces F_E^n.

    G_ET^m = sum_n H1(n-m) G_E^n + sum_n l_mn x F_E^n, with l_mn = sum_i H1(i-m) H2(i-n) l_i
    (Eq. 23) the vector from O_m (m = 0: the mass centre of B0) to O_n; for m = 0 the first
    sum runs over every body (Eq. 37). The paper assumes sum F_E^n = 0 (the composite mass
    centre on its circular orbit): the caller removes the net force first.

    Parameters
    ----------
    arrays : ChainArrays
    theta : (N+1,) array
        Absolute angles phi_0p of the bodies from the local vertical, rad (they turn l_i into
        F_t).
    torque : (N+1,) array
        G_E^p . t3, N m: about the mass centre of B0 (p = 0) and about the hinge O_n (n >= 1).
    force : (N+1, 2) array
        F_E^p in the orbit plane, F_t components (t1, t2), N: at the mass centre of B0 (p = 0;
        it has no moment arm l_m0 and drops out) and at the hinge O_n (n >= 1).

    Returns
    -------
    (N+1,) array
        [G_ET, G_ET^1, ..., G_ET^N], N m: the generalized forces on the relative angles phi_m.
    """
    n_b = len(theta)
    N = n_b - 1
    c, s = np.cos(theta), np.sin(theta)
    # l_i in F_t: body-frame (x, y) turned by theta_i about t3
    ell = np.stack([c * arrays.l[:, 0] - s * arrays.l[:, 1],
                    s * arrays.l[:, 0] + c * arrays.l[:, 1]], axis=-1)
    out = np.zeros(n_b)
    for m in range(N + 1):
        acc = sum(H1(n - m) * torque[n] for n in range(N + 1))
        for n in range(1, N + 1):
            lmn = sum(H1(i - m) * H2(i - n) * ell[i] for i in range(N))
            if isinstance(lmn, int):  # empty sum
                continue
            acc += lmn[0] * force[n, 1] - lmn[1] * force[n, 0]
        out[m] = acc
    return out


def total_external_torques(body_torque: np.ndarray) -> np.ndarray:
    """G_ET (Eq. 37) and G_ET^m (Eq. 39) for torques only: sum_n H1(n-m) G_E^n.

    Parameters
    ----------
    body_torque : (N+1,) array
        G_E^p . t3 on each body, N m.

    Returns
    -------
    (N+1,) array
        [G_ET, G_ET^1, ..., G_ET^N], N m (external forces F_E^n are not modelled).
    """
    N = len(body_torque) - 1
    return np.array([sum(H1(n - m) * body_torque[n] for n in range(N + 1))
                     for m in range(N + 1)])


def eq45_residual(
    arrays: ChainArrays,
    phi: np.ndarray,
    dphi: np.ndarray,
    ddphi: np.ndarray,
    body_torque: np.ndarray | None = None,
    hinge_torque: np.ndarray | None = None,
) -> np.ndarray:
    """Left side minus right side of the nonlinear planar equations, Eq. (45).

    Row 0 (B0): sum_p I'_p0^33 dOmega_p + Omega sum_p lambda'_0p Omega_p - 3 Omega^2 I''_00^12
    - G_ET; row m (B_m): the same with index m and right side G_ET^m + G_H^(m-1,m) (Eq. 56c).

    Parameters
    ----------
    arrays : ChainArrays
        The chain.
    phi, dphi, ddphi : (N+1,) relative angles phi_p (rad), Omega_p (rad/s), dOmega_p/dt.
    body_torque : (N+1,) G_E^p . t3 on each body, N m.
    hinge_torque : (N+1,) G_H^(n-1,n) . t3 on B_n (index 0 unused), N m.
    """
    n = arrays.n
    body_torque = np.zeros(n) if body_torque is None else np.asarray(body_torque, float)
    hinge_torque = np.zeros(n) if hinge_torque is None else np.asarray(hinge_torque, float)
    g = geometry(arrays, phi)
    Ip = inertia_33_prime(arrays, g)
    lam = gyro_lambda_prime(arrays, g)
    I12 = inertia_12_0q_double_prime(arrays, g, phi)
    w = arrays.omega
    lhs = Ip.T @ ddphi + w * lam @ dphi - 3.0 * w**2 * I12
    rhs = total_external_torques(body_torque)
    rhs[1:] += hinge_torque[1:]
    return lhs - rhs


def eq45_matrices(arrays: ChainArrays, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """Mass I'^33 (Eq. 46), gyroscopic Omega lambda' (Eq. 51) and -3 Omega^2 I''^12 (Eq. 52).

    Parameters
    ----------
    arrays : ChainArrays
    phi : (N+1,) array
        Relative angles, rad.

    Returns
    -------
    M : (N+1, N+1) array
        kg m^2, row m = equation of B_m.
    G : (N+1, N+1) array
        Omega lambda'_mp, N m s.
    f : (N+1,) array
        N m. Eq. (45) reads ``M dOmega + G Omega + f = G_ET`` (row 0) and
        ``= G_ET^m + G_H^(m-1,m)`` (row m).
    """
    g = geometry(arrays, phi)
    w = arrays.omega
    return (inertia_33_prime(arrays, g).T, w * gyro_lambda_prime(arrays, g),
            -3.0 * w**2 * inertia_12_0q_double_prime(arrays, g, phi))


def stiffness_K(arrays: ChainArrays) -> np.ndarray:
    """The stiffness matrix K of Eq. (55), from the components along the local vertical.

    -K_qp = H1(-p)H1(-q)(I_0^11 - I_0^22) + sum_n H1(n-p)H1(n-q)(I_n^11 - I_n^22)
            - sum_n m_n c_0n,a d_npq + M_00,a h_pq,
    d_npq = sum_i H2(i-n)H1(i-p)H1(i-q) l_i,a + H1(n-p)H1(n-q) c_n,a  (55b),
    h_pq = -(1/m) sum_n m_n d_npq  (55c),
    c_0n,a = sum_i H2(i-n) l_i,a + c_n,a,  M_00,a = -sum_n m_n c_0n,a  (55d).
    The physical stiffness is 3 Omega^2 K (Eqs. 54, 57a).

    Parameters
    ----------
    arrays : ChainArrays
        Only the components l_i,a and c_n,a along body axis 1 (the local vertical at
        equilibrium) enter.

    Returns
    -------
    (N+1, N+1) array
        K, kg m^2 (symmetric).
    """
    N = arrays.n - 1
    m = arrays.m.sum()
    la = arrays.l[:, 0]
    ca = arrays.c[:, 0]
    d11_22 = arrays.Ip[:, 0, 0] - arrays.Ip[:, 1, 1]

    def d(n: int, p: int, q: int) -> float:
        return (sum(H2(i - n) * H1(i - p) * H1(i - q) * la[i] for i in range(N))
                + H1(n - p) * H1(n - q) * ca[n])

    c0 = [0.0] + [sum(H2(i - n) * la[i] for i in range(N)) + ca[n] for n in range(1, N + 1)]
    M00 = -sum(arrays.m[n] * c0[n] for n in range(1, N + 1))
    K = np.zeros((N + 1, N + 1))
    for q in range(N + 1):
        for p in range(N + 1):
            h = -sum(arrays.m[n] * d(n, p, q) for n in range(1, N + 1)) / m
            minus_k = H1(-p) * H1(-q) * d11_22[0]
            minus_k += sum(H1(n - p) * H1(n - q) * d11_22[n] for n in range(1, N + 1))
            minus_k -= sum(arrays.m[n] * c0[n] * d(n, p, q) for n in range(1, N + 1))
            minus_k += M00 * h
            K[q, p] = -minus_k
    return K


def linear_model_57(arrays: ChainArrays) -> tuple[np.ndarray, np.ndarray]:
    """M and 3 Omega^2 K of Eq. (57a), M phi'' + 3 Omega^2 K phi = G_E + G_H.

    M is I'^33 (Eq. 46) at phi = 0 (attitude dependence ignored, as the paper says after 56c).

    Parameters
    ----------
    arrays : ChainArrays
        A chain whose l_i and c_n lie on the local vertical (axis 1) at phi = 0.

    Returns
    -------
    M : (N+1, N+1) array
        kg m^2.
    K3 : (N+1, N+1) array
        3 Omega^2 K, N m/rad.
    """
    g = geometry(arrays, np.zeros(arrays.n))
    return inertia_33_prime(arrays, g), 3.0 * arrays.omega**2 * stiffness_K(arrays)


def input_vectors_57b(body_torque: np.ndarray,
                      hinge_torque: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """G_E and G_H of Eq. (57b), the right side of Eq. (57a).

    Parameters
    ----------
    body_torque : (N+1,) array
        G_E^p . t3 on each body, N m.
    hinge_torque : (N+1,) array
        G_H^(n-1,n) . t3, entry n at hinge O_n (entry 0 unused), N m.

    Returns
    -------
    G_E : (N+1,) array
        [G_ET, G_ET^1, ..., G_ET^N] (Eqs. 37, 39, 56c).
    G_H : (N+1,) array
        [0, G_H^01, ..., G_H^(N-1,N)].
    """
    G_H = np.array(hinge_torque, dtype=float)
    G_H[0] = 0.0
    return total_external_torques(np.asarray(body_torque, float)), G_H


def two_body_rhs_58(G_E0: float, G_E1: float, G_H01: float) -> np.ndarray:
    """Right side of the two-body Eq. (58): [G_E^0 + G_E^1, G_E^1 + G_H^01], N m."""
    return np.array([G_E0 + G_E1, G_E1 + G_H01])


def two_body_eq59(m0: float, m1: float, l0: float, c1: float,
                  I0: tuple[float, float, float],
                  I1: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The two-body mass and stiffness matrices exactly as printed in Eq. (59).

    Parameters
    ----------
    m0, m1 : float
        Masses, kg.
    l0, c1 : float
        l_0a and c_1a along the local vertical, m.
    I0, I1 : tuple of float
        Principal moments (I^11, I^22, I^33), kg m^2.

    Returns
    -------
    M, K : (2, 2) arrays
        Of Eq. (58), kg m^2; the physical stiffness is 3 Omega^2 K.
    """
    m = m0 + m1
    red = m0 * m1 / m
    M = np.array([[I0[2] + I1[2] + red * (l0 + c1) ** 2, I1[2] + red * c1 * (l0 + c1)],
                  [I1[2] + red * c1 * (l0 + c1), I1[2] + red * c1**2]])
    k00 = (I0[1] - I0[0]) + (I1[1] - I1[0]) + red * (l0 + c1) * l0
    k01 = I1[1] - I1[0]
    K = np.array([[k00, k01], [k01, k01]])
    return M, K


def two_body_corrected(m0: float, m1: float, l0: float, c1: float,
                       I0: tuple[float, float, float],
                       I1: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The two-body (M, K) of Eq. (58) as they follow from Eq. (55) and first principles.

    K_00 = dI_0 + dI_1 + m0 m1 (l0 + c1)^2 / m,  K_01 = K_11 = dI_1 + m0 m1 c1 (l0 + c1) / m,
    dI = I^22 - I^11 (see docs/errata.md, E2). M is as printed.

    Parameters
    ----------
    m0, m1, l0, c1, I0, I1
        As in :func:`two_body_eq59`.

    Returns
    -------
    M, K : (2, 2) arrays
        kg m^2.
    """
    M, _ = two_body_eq59(m0, m1, l0, c1, I0, I1)
    red = m0 * m1 / (m0 + m1)
    d0, d1 = I0[1] - I0[0], I1[1] - I1[0]
    k00 = d0 + d1 + red * (l0 + c1) ** 2
    k01 = d1 + red * c1 * (l0 + c1)
    return M, np.array([[k00, k01], [k01, k01]])


def hinge_forces_eq28(m: np.ndarray, ell: np.ndarray, c: np.ndarray, e: np.ndarray,
                      Omega_p: np.ndarray, dOmega_p: np.ndarray, Omega: float,
                      F_E: np.ndarray | None = None) -> np.ndarray:
    """The three-dimensional hinge forces of Eqs. (23), (27)-(29), coded literally.

    Eq. (28): ``-F_H^(i+1,i) + sum_n H2(i - n) F_E^n = sum_p M'_ip x dOmega_p
    + 2 Omega sum_p (M'_ip t3 - t3 . M'_ip U) . Omega_p + Omega^2 delta_i . (t3 t3 - 3 t1 t1)``
    with ``M'_ip = M_ip - mu_i M_0p / m`` (Eq. 29) and, from Eq. (23),
    ``l_pn = sum_i H1(i - p) H2(i - n) l_i``, ``c_pn = l_pn + H1(n - p) c_n``,
    ``mu_i = sum_n H2(i - n) m_n``, ``M_ip = -sum_n H2(i - n) m_n c_pn``,
    ``delta_i = sum_n H2(i - n) m_n e_n``. Eq. (27) has already eliminated e_0's
    derivatives. The paper drops every term of the type Omega_p x Omega_q (Sec. II), so this is
    exact only up to terms quadratic in the relative rates (``docs/errata.md``, E7).

    Parameters
    ----------
    m : (N+1,) array
        Masses m_p, kg.
    ell : (N+1, 3) array
        l_i, F_t components, m (row N unused).
    c : (N+1, 3) array
        c_n, F_t components, m (row 0 unused).
    e : (N+1, 3) array
        e_p, composite mass centre to the mass centre of B_p, F_t components, m.
    Omega_p : (N+1, 3) array
        Omega_0: B0's angular velocity relative to F_t; Omega_n: B_n's relative to B_(n-1);
        F_t components, rad/s.
    dOmega_p : (N+1, 3) array
        Their time derivatives (in B_p, the frame of Eq. 32's dOmega_0), rad/s^2.
    Omega : float
        Orbital rate, rad/s.
    F_E : (N+1, 3) array, optional
        External forces F_E^n at the hinges O_n, N (row 0 unused).

    Returns
    -------
    (N, 3) array
        -F_H^(i+1,i) = F_H^(i,i+1), the force B_i exerts on B_(i+1) at O_(i+1), for
        i = 0..N-1, F_t components, N.
    """
    N = len(m) - 1
    t1 = np.array([1.0, 0.0, 0.0])
    t3 = np.array([0.0, 0.0, 1.0])
    total = float(np.sum(m))
    F_E = np.zeros((N + 1, 3)) if F_E is None else np.asarray(F_E, dtype=float)
    zero = np.zeros(3)
    ell_pn = np.zeros((N + 1, N + 1, 3))
    c_pn = np.zeros((N + 1, N + 1, 3))
    for p in range(N + 1):
        for n in range(1, N + 1):
            ell_pn[p, n] = sum((H1(i - p) * H2(i - n) * ell[i] for i in range(N)), zero)
            c_pn[p, n] = ell_pn[p, n] + H1(n - p) * c[n]

    def mu(i: int) -> float:
        return sum(H2(i - n) * m[n] for n in range(1, N + 1))

    def M(i: int, p: int) -> np.ndarray:
        return -sum((H2(i - n) * m[n] * c_pn[p, n] for n in range(1, N + 1)), zero)

    out = np.zeros((N, 3))
    for i in range(N):
        delta_i = sum((H2(i - n) * m[n] * e[n] for n in range(1, N + 1)), zero)
        rhs = (Omega**2 * ((delta_i @ t3) * t3 - 3.0 * (delta_i @ t1) * t1))
        for p in range(N + 1):
            M_prime = M(i, p) - mu(i) * M(0, p) / total  # Eq. (29)
            rhs = rhs + np.cross(M_prime, dOmega_p[p])
            rhs = rhs + 2.0 * Omega * (M_prime * (t3 @ Omega_p[p]) - (t3 @ M_prime) * Omega_p[p])
        external = sum((H2(i - n) * F_E[n] for n in range(1, N + 1)), zero)
        out[i] = rhs - external
    return out
