"""The exact planar equations in CasADi, in relative angles, for optimal control.

A symbolic transcription of :func:`chainsat.dynamics.exact.planar_terms` and
:func:`chainsat.dynamics.exact.accelerations` from the same precomputed constants
(:class:`chainsat.dynamics.exact.PlanarModel`: W, a, b and the chain arrays). With theta = T phi
(Eq. 47) the equations of motion are

    M(theta) theta'' + 2 Omega P'(theta) theta' + P'(theta)(theta' o theta') + dV/dtheta = Q,

M_kj = I33_k delta_kj + a_kj cos(theta_j - theta_k) + b_kj sin(theta_j - theta_k),
P'_kj = b_kj cos(theta_j - theta_k) - a_kj sin(theta_j - theta_k),
dV/dtheta_k = 3 Omega^2 [r'_k Ip_k r_k - sum_j r'_k W_kj r_j], r_k = (cos theta_k, -sin theta_k),
Q = G_E + T^-T (G_H - k phi - d phi') (hinge torques act on the relative angles). The relative
accelerations are phi'' = T^-1 theta''. Dropping the quadratic-rate term gives the paper's
Eq. (45).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import OptionalModule
from ..model import ChainArrays
from . import exact

ca = OptionalModule("casadi", "control", "optimal maneuvers (chainsat maneuver)")


def _shift_down(v: ca.SX) -> ca.SX:
    """(0, v_0, .., v_(n-2)): casadi's empty slices of a 1-vector do not stack as 0 x 1."""
    n = v.shape[0]
    return ca.vertcat(0, v[: n - 1]) if n > 1 else ca.SX.zeros(1)


def _shift_up(v: ca.SX) -> ca.SX:
    """(v_1, .., v_(n-1), 0)."""
    n = v.shape[0]
    return ca.vertcat(v[1:], 0) if n > 1 else ca.SX.zeros(1)


def _absolute(phi: ca.SX) -> ca.SX:
    """theta = T phi (Eq. 47) as a cumulative sum."""
    return ca.cumsum(phi)


def _planar_terms_sx(model: exact.PlanarModel, phi: ca.SX, dphi: ca.SX, body: ca.SX,
                     hinge: ca.SX, quadratic: bool) -> tuple[ca.SX, ca.SX]:
    """(M(theta), rhs) of M theta'' = rhs in absolute angles, symbolically."""
    ar: ChainArrays = model.arrays
    n = ar.n
    theta = _absolute(phi)
    dtheta = _absolute(dphi)
    cs, sn = ca.cos(theta), ca.sin(theta)
    M = ca.SX(n, n)
    dP = ca.SX(n, n)
    for k in range(n):
        for j in range(n):
            # cos(theta_j - theta_k), sin(theta_j - theta_k) without a second trig call
            cd = cs[j] * cs[k] + sn[j] * sn[k]
            sd = sn[j] * cs[k] - cs[j] * sn[k]
            M[k, j] = model.a[k, j] * cd + model.b[k, j] * sd
            dP[k, j] = model.b[k, j] * cd - model.a[k, j] * sd
        M[k, k] += ar.I33[k]
    w2 = 3.0 * ar.omega**2
    grav = []
    for k in range(n):
        r_k = ca.vertcat(cs[k], -sn[k])
        dr_k = ca.vertcat(-sn[k], -cs[k])
        g = ca.mtimes([dr_k.T, ca.DM(ar.Ip[k]), r_k])
        for j in range(n):
            r_j = ca.vertcat(cs[j], -sn[j])
            g -= ca.mtimes([dr_k.T, ca.DM(model.W[k, j]), r_j])
        grav.append(w2 * g)
    gravity = ca.vertcat(*grav)
    # Hinge torques, springs and dampers act on phi: Q_theta = T^-T q_phi.
    h0 = ca.SX(hinge)
    h0[0] = 0
    q_phi = h0 - ca.DM(ar.k) * phi - ca.DM(ar.d) * dphi
    q_theta = body + q_phi - _shift_up(q_phi)
    rhs = q_theta - 2.0 * ar.omega * ca.mtimes(dP, dtheta) - gravity
    if quadratic:
        rhs -= ca.mtimes(dP, dtheta * dtheta)
    return M, rhs


def accelerations_sx(model: exact.PlanarModel, phi: ca.SX, dphi: ca.SX, body: ca.SX,
                     hinge: ca.SX, quadratic: bool = True) -> ca.SX:
    """Relative accelerations phi'' (rad/s^2) of the exact planar model, symbolically.

    Parameters
    ----------
    model : exact.PlanarModel
        Precomputed constants.
    phi, dphi : SX (n,)
        Relative angles (rad) and rates (rad/s).
    body : SX (n,)
        External torques G_E^p on each body, N m.
    hinge : SX (n,)
        Hinge torques G_H^(n-1,n) on B_n (reaction on B_(n-1)); entry 0 is ignored.
    quadratic : bool
        Keep the centripetal terms (exact model); False is Eq. (45).

    Returns
    -------
    SX (n,)
    """
    M, rhs = _planar_terms_sx(model, phi, dphi, body, hinge, quadratic)
    ddtheta = ca.solve(M, rhs)
    return ddtheta - _shift_down(ddtheta)  # phi'' = T^-1 theta''


def residual_sx(model: exact.PlanarModel, phi: ca.SX, dphi: ca.SX, ddphi: ca.SX, body: ca.SX,
                hinge: ca.SX, quadratic: bool = True) -> ca.SX:
    """Implicit form M(theta) T phi'' - rhs (N m, one row per absolute-angle equation).

    Zero exactly on the motion; no matrix inverse, so its derivatives stay small and sparse,
    which is what makes an implicit-dynamics NLP cheap per iteration.
    """
    M, rhs = _planar_terms_sx(model, phi, dphi, body, hinge, quadratic)
    return ca.mtimes(M, _absolute(ddphi)) - rhs


@dataclass(frozen=True)
class NLPDynamics:
    """Everything the maneuver transcription needs from a model, as CasADi functions.

    The collocation in :mod:`chainsat.control.maneuver` uses only these fields, so any model
    that provides them (the planar chain here; a three-dimensional one with quaternion
    coordinates) plugs in unchanged.

    Attributes
    ----------
    name : str
    n_q, n_v : int
        Numbers of coordinates q and of velocities v (equal for the planar chain; a quaternion
        body has 4 coordinates and 3 velocities).
    n_u : int
        Number of inputs u (all actuators the model has; the maneuver picks a subset).
    residual : casadi.Function
        ``(q, v, a, u) -> r`` (n_v,): the equations of motion in implicit form, r = 0 on the
        motion, a = dv/dt; r in N m for the planar chain (M a - f), in rad/s^2 for the
        three-dimensional model (a - f, :mod:`chainsat.dynamics.casadi_spatial`).
    residual_scale : (n_v,) array
        Size of each residual row per unit of a (planar: kg m^2, the diagonal of the mass
        matrix at the start; three-dimensional: one), used to scale the constraint rows.
    qdot : casadi.Function
        ``(q, v) -> dq/dt`` (n_q,): the kinematics (v itself for angles).
    rates : casadi.Function
        ``(q, v) -> w`` (n_u,): the rate of the coordinate each input drives, so that the
        input's mechanical power is u * w.
    q_equality : casadi.Function or None
        ``q -> c(q)`` that must vanish along the motion (a quaternion's unit norm); None for
        unconstrained coordinates.
    """

    name: str
    n_q: int
    n_v: int
    n_u: int
    residual: ca.Function
    residual_scale: np.ndarray
    qdot: ca.Function
    rates: ca.Function
    q_equality: ca.Function | None = None


def planar_dynamics(arrays: ChainArrays, quadratic: bool = True) -> NLPDynamics:
    """The exact planar chain (relative angles) as :class:`NLPDynamics`.

    Inputs u = [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)] (N m), as in
    :func:`chainsat.control.statespace.input_names`. Driven rates: the absolute rate
    dphi_0p/dt for G_E^p, the hinge rate dphi_n/dt for G_H^(n-1,n).
    """
    model = exact.PlanarModel.from_arrays(arrays)
    n = arrays.n
    q, v, a = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("a", n)
    u = ca.SX.sym("u", 2 * n - 1)
    body = u[:n]
    hinge = ca.vertcat(0, u[n:]) if n > 1 else ca.SX.zeros(1)
    r = residual_sx(model, q, v, a, body, hinge, quadratic)
    residual = ca.Function("chain_residual", [q, v, a, u], [r], ["q", "v", "a", "u"], ["r"])
    M0 = exact.planar_terms(model, np.zeros(n), np.zeros(n)).M
    qdot = ca.Function("chain_qdot", [q, v], [v], ["q", "v"], ["qdot"])
    w = ca.vertcat(_absolute(v), v[1:]) if n > 1 else _absolute(v)
    rates = ca.Function("chain_rates", [q, v], [w], ["q", "v"], ["w"])
    return NLPDynamics(name="planar chain" + ("" if quadratic else " (Eq. 45)"), n_q=n, n_v=n,
                       n_u=2 * n - 1, residual=residual,
                       residual_scale=np.abs(np.diag(M0)).copy(), qdot=qdot, rates=rates)


def accelerations_function(arrays: ChainArrays, quadratic: bool = True) -> ca.Function:
    """CasADi Function ``f(phi, dphi, body, hinge) -> phi''`` of the exact model (SX inside).

    Parameters
    ----------
    arrays : ChainArrays
        The chain (``Spacecraft.arrays``).
    quadratic : bool
        Exact model (True) or the paper's Eq. (45) (False).
    """
    model = exact.PlanarModel.from_arrays(arrays)
    n = arrays.n
    phi, dphi = ca.SX.sym("phi", n), ca.SX.sym("dphi", n)
    body, hinge = ca.SX.sym("body", n), ca.SX.sym("hinge", n)
    dd = accelerations_sx(model, phi, dphi, body, hinge, quadratic)
    return ca.Function("chain_accelerations", [phi, dphi, body, hinge], [dd],
                       ["phi", "dphi", "body", "hinge"], ["ddphi"])


def numeric_accelerations(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray,
                          body: np.ndarray, hinge: np.ndarray,
                          quadratic: bool = True) -> np.ndarray:
    """The numpy reference: :func:`chainsat.dynamics.exact.accelerations` in relative angles.

    Includes the hinge springs and dampers like the CasADi function (for tests and replays).
    """
    model = exact.PlanarModel.from_arrays(arrays)
    n = arrays.n
    T = exact.relative_to_absolute(n)
    q_phi = np.array(hinge, dtype=float)
    q_phi[0] = 0.0
    q_phi = q_phi + exact.spring_damper_torques(arrays, phi, dphi)
    q_theta = np.asarray(body, float) + exact.hinge_forces_to_absolute(q_phi)
    dd = exact.accelerations(model, T @ phi, T @ dphi, q_theta, quadratic=quadratic)
    return np.diff(dd, prepend=0.0)
