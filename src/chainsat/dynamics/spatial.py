"""Three-dimensional attitude dynamics of the chain (Kane's method, numerical).

The planar model (:mod:`chainsat.dynamics.exact`, the paper's Eq. 45) assumes the whole chain
stays in the orbit plane. This module drops that assumption: B0 has a full attitude (roll,
pitch, yaw) relative to the orbital frame F_t, the hinges stay revolute about their body-fixed
axis 3 (the orbit normal when the chain is at rest on the vertical), and every body keeps its
full 3x3 inertia and the out-of-plane components of l and c. The gravity field is the same
second-order (gravity-gradient) field as the paper's Eqs. (4) and (8), with the composite mass
centre on the circular orbit (Eq. 5), so the planar model is the special case of planar
initial conditions and planar geometry.

Generalized speeds u = [w0 (3), dphi_1..dphi_N]: w0 is B0's angular velocity relative to F_t
in F_t components, dphi_n the hinge rates. State y = [q (4, B0 -> F_t, scalar first),
phi (N), u (3 + N)]. The equations are Kane's, ``sum_p V_pj . (F_p - m_p a_p) +
sum_k W_kj . (G_k - I_k alpha_k - w_k x I_k w_k) = 0``, with partial velocities from the
mass-centre kinematics e_p = sum_k R_k v_pk of :func:`exact.mass_centre_vectors`. Cost is
O(N^2) per call; meant for moderate chains and for checking what the planar model leaves out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Spacecraft
from .exact import mass_centre_vectors

T1 = np.array([1.0, 0.0, 0.0])
T3 = np.array([0.0, 0.0, 1.0])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of the unit quaternion q = (w, x, y, z) (Hamilton, active)."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def quat_from_body_angles(angle3: float, angle2: float, angle1: float) -> np.ndarray:
    """Quaternion (B0 -> F_t) of body-axis rotations 3, then 2, then 1 (rad).

    ``angle3`` about axis 3 is the paper's pitch phi_0 (about the orbit normal); ``angle2`` and
    ``angle1`` then tilt the body about its (new) axes 2 and 1.
    """
    def axis_quat(axis: int, angle: float) -> np.ndarray:
        q = np.zeros(4)
        q[0] = np.cos(angle / 2)
        q[1 + axis] = np.sin(angle / 2)
        return q

    return quat_mul(quat_mul(axis_quat(2, angle3), axis_quat(1, angle2)), axis_quat(0, angle1))


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _rot3(angle: float) -> np.ndarray:
    cs, sn = np.cos(angle), np.sin(angle)
    return np.array([[cs, -sn, 0.0], [sn, cs, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class SpatialModel:
    """Constant data of the 3-D chain (SI, body frames)."""

    m: np.ndarray  # (n,)
    inertia: np.ndarray  # (n, 3, 3) central, body frame
    v: np.ndarray  # (n, n, 3) mass-centre vectors v_pk, body frame of k
    omega: float

    @classmethod
    def from_spacecraft(cls, sc: Spacecraft) -> SpatialModel:
        """Build from a spacecraft, keeping out-of-plane geometry and full inertias."""
        m = np.array([b.mass for b in sc.bodies])
        l = np.array([b.l for b in sc.bodies])
        c = np.array([b.c for b in sc.bodies])
        return cls(m, np.array([b.inertia for b in sc.bodies]), mass_centre_vectors(m, l, c),
                   sc.orbit.rate)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return int(self.m.shape[0])


def _kinematics(model: SpatialModel, q: np.ndarray, phi: np.ndarray):
    n = model.n
    R = np.empty((n, 3, 3))
    R[0] = quat_to_matrix(q)
    for k in range(1, n):
        R[k] = R[k - 1] @ _rot3(phi[k - 1])
    axes = R[:, :, 2]  # hinge n's axis (axis 3 of B_(n-1) and of B_n) in F_t
    return R, axes


def partial_angular_velocities(axes: np.ndarray) -> np.ndarray:
    """W[k, :, j] = d(omega_k)/du_j in F_t: identity for w0, hinge axes for dphi_n, n <= k."""
    n = axes.shape[0]
    W = np.zeros((n, 3, 3 + n - 1))
    for k in range(n):
        W[k, :, :3] = np.eye(3)
        for h in range(1, k + 1):
            W[k, :, 2 + h] = axes[h]
    return W


def rhs(model: SpatialModel, y: np.ndarray, body_torque: np.ndarray | None = None,
        hinge_torque: np.ndarray | None = None) -> np.ndarray:
    """dy/dt of the 3-D chain.

    Parameters
    ----------
    model : SpatialModel
    y : (4 + N + 3 + N,) state [q, phi_1..phi_N, w0 (F_t), dphi_1..dphi_N].
    body_torque : (n, 3) external torques on each body, F_t components, N m.
    hinge_torque : (n,) torque about hinge n's axis on B_n (reaction on B_(n-1)), N m.
    """
    n = model.n
    N = n - 1
    q = y[:4]
    phi = y[4:4 + N]
    u = y[4 + N:]
    w0, dphi = u[:3], u[3:]
    R, axes = _kinematics(model, q, phi)
    W = partial_angular_velocities(axes)
    w_rel = np.einsum("kaj,j->ka", W, u)  # angular velocity of each body relative to F_t
    w_in = w_rel + model.omega * T3
    J = np.einsum("kab,kbc,kdc->kad", R, model.inertia, R)  # inertia in F_t
    wv = np.einsum("kab,pkb->pka", R, model.v)  # w_pk = R_k v_pk
    e = wv.sum(axis=1)
    # d/dt|_t of the partial angular velocities at du/dt = 0: hinge axis h turns with B_(h-1)
    dW_u = np.zeros((n, 3))
    for k in range(n):
        for h in range(1, k + 1):
            dW_u[k] += np.cross(w_rel[h - 1], axes[h]) * dphi[h - 1]
    # partial velocities of mass centres: V[p, :, j] = sum_k W[k,:,j] x w_pk
    V = -np.einsum("pkab,kbj->paj", _skew_batch(wv), W)
    # mass-centre acceleration at du/dt = 0 (relative to F_t, then Coriolis/centrifugal)
    de = np.einsum("kab,pkb->pa", _skew_batch(w_rel), wv)
    dde0 = (np.cross(dW_u[None, :, :], wv).sum(axis=1)
            + np.cross(w_rel[None], np.cross(w_rel[None], wv)).sum(axis=1))
    Om = model.omega * T3
    a0 = dde0 + 2.0 * np.cross(Om, de) + np.cross(Om, np.cross(Om, e))
    F = -model.omega**2 * model.m[:, None] * (e - 3.0 * np.outer(e @ T1, T1))  # Eq. (4)
    alpha0 = dW_u + np.cross(Om, w_rel)  # inertial angular acceleration at du/dt = 0
    G = 3.0 * model.omega**2 * np.cross(T1, J @ T1)  # Eq. (8)
    if body_torque is not None:
        G = G + body_torque
    Jw = np.einsum("kab,kb->ka", J, w_in)
    torque_res = G - np.einsum("kab,kb->ka", J, alpha0) - np.cross(w_in, Jw)
    force_res = F - model.m[:, None] * a0
    Mass = (np.einsum("p,paj,pai->ji", model.m, V, V)
            + np.einsum("kaj,kab,kbi->ji", W, J, W))
    rhs_u = np.einsum("paj,pa->j", V, force_res) + np.einsum("kaj,ka->j", W, torque_res)
    if hinge_torque is not None:
        rhs_u[3:] += hinge_torque[1:]
    du = np.linalg.solve(Mass, rhs_u)
    dq = 0.5 * quat_mul(np.concatenate([[0.0], w0]), q)
    return np.concatenate([dq, dphi, du])


def _skew_batch(v: np.ndarray) -> np.ndarray:
    out = np.zeros((*v.shape, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def jacobi_integral(model: SpatialModel, y: np.ndarray) -> float:
    """h = T2 - T0 + V in the orbiting frame (J); conserved without dampers or inputs.

    T2 is the kinetic energy of the motion relative to F_t, T0 that of the frame's rotation
    alone, V the gravity-gradient potential (including each body's inertia term).
    """
    n = model.n
    N = n - 1
    q, phi, u = y[:4], y[4:4 + N], y[4 + N:]
    R, axes = _kinematics(model, q, phi)
    W = partial_angular_velocities(axes)
    w_rel = np.einsum("kaj,j->ka", W, u)
    J = np.einsum("kab,kbc,kdc->kad", R, model.inertia, R)
    wv = np.einsum("kab,pkb->pka", R, model.v)
    e = wv.sum(axis=1)
    de = np.cross(w_rel[None], wv).sum(axis=1)
    Om = model.omega * T3
    T2 = 0.5 * np.sum(model.m * np.sum(de**2, axis=1)) + 0.5 * np.einsum(
        "ka,kab,kb->", w_rel, J, w_rel)
    T0 = 0.5 * np.sum(model.m * np.sum(np.cross(Om, e) ** 2, axis=1)) + 0.5 * np.einsum(
        "a,kab,b->", Om, J, Om)
    w2 = model.omega**2
    V = (-0.5 * w2 * np.sum(model.m * (3.0 * (e @ T1) ** 2 - np.sum(e**2, axis=1)))
         + 0.5 * w2 * np.sum(3.0 * J[:, 0, 0] - np.trace(J, axis1=1, axis2=2)))
    return float(T2 - T0 + V)


def planar_state(phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """The 3-D state of a planar configuration: relative angles phi (rad), rates (rad/s)."""
    n = len(phi)
    q = np.array([np.cos(phi[0] / 2), 0.0, 0.0, np.sin(phi[0] / 2)])
    w0 = np.array([0.0, 0.0, dphi[0]])
    return np.concatenate([q, phi[1:], w0, dphi[1:]]) if n > 1 else np.concatenate([q, w0])


def linearize_numeric(model: SpatialModel, y_eq: np.ndarray, h: float = 1e-7) -> np.ndarray:
    """State matrix of the 3-D chain about ``y_eq`` by central differences, in the
    minimal state [small rotation of B0 (3), phi (N), w0 (3), dphi (N)]."""
    n = model.n
    N = n - 1
    nx = 2 * (3 + N)
    A = np.zeros((nx, nx))
    q_eq = y_eq[:4]

    def to_full(x: np.ndarray) -> np.ndarray:
        dq = np.concatenate([[1.0], 0.5 * x[:3]])
        q = quat_mul(dq / np.linalg.norm(dq), q_eq)
        return np.concatenate([q, y_eq[4:4 + N] + x[3:3 + N], y_eq[4 + N:] + x[3 + N:]])

    def to_min(dy: np.ndarray, y: np.ndarray) -> np.ndarray:
        q = y[:4]
        # small-rotation rate: 2 * vector part of dq * conj(q)
        conj = q * np.array([1.0, -1.0, -1.0, -1.0])
        rot_rate = 2.0 * quat_mul(dy[:4], conj)[1:]
        return np.concatenate([rot_rate, dy[4:]])

    for j in range(nx):
        dx = np.zeros(nx)
        dx[j] = h
        yp, ym = to_full(dx), to_full(-dx)
        A[:, j] = (to_min(rhs(model, yp), yp) - to_min(rhs(model, ym), ym)) / (2 * h)
    return A


def modes_3d(sc: Spacecraft) -> tuple[np.ndarray, bool]:
    """Frequencies (cycles per orbit) of the 3-D chain about phi = 0 on the local vertical.

    Returns the imaginary parts of the state matrix's eigenvalues in the upper half-plane,
    divided by Omega and sorted, and whether no eigenvalue has a positive real part (beyond
    round-off). The pitch-plane frequencies of :func:`chainsat.linearize` are among them; the
    rest are the roll/yaw modes that the planar model leaves out.
    """
    model = SpatialModel.from_spacecraft(sc)
    n = model.n
    y_eq = np.concatenate([[1.0, 0.0, 0.0, 0.0], np.zeros(n - 1), np.zeros(3 + n - 1)])
    A = linearize_numeric(model, y_eq, h=1e-6)
    lam = np.linalg.eigvals(A) / model.omega
    stable = bool(np.all(lam.real <= 1e-5 * np.max(np.abs(lam))))
    freqs = np.sort(np.abs(lam.imag[lam.imag > 1e-9]))
    return freqs, stable
