"""Minimum-energy steering of the linear model in closed form (controllability Gramian).

For x' = A x + B u (Eq. 57a in first-order form, x = [phi - phi_eq, dphi/dt]) the control that
steers x(0) = x0 to x(T) = xT with the least integral of u^T R u dt is

    u(t) = R^-1 B^T exp(A^T (T - t)) lambda,   W(T) lambda = xT - exp(A T) x0,

with the controllability Gramian W(t) = int_0^t exp(A s) B R^-1 B^T exp(A^T s) ds, and the
state follows x(t) = exp(A t) x0 + W(t) exp(A^T (T - t)) lambda; the cost is d^T W^-1 d. W(t)
comes from one matrix exponential (Van Loan, 1978):
expm([[-A, B R^-1 B^T], [0, A^T]] t) = [[., F12], [0, F22]] and W(t) = F22^T F12.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ..errors import ModelError
from ..linear import LinearModel
from .statespace import input_names, resolve_actuators


def gramian(A: np.ndarray, BRB: np.ndarray, t: float) -> np.ndarray:
    """Controllability Gramian W(t) = int_0^t e^(A s) BRB e^(A^T s) ds (Van Loan's method)."""
    n = A.shape[0]
    big = np.block([[-A, BRB], [np.zeros((n, n)), A.T]]) * t
    F = linalg.expm(big)
    W = F[n:, n:].T @ F[:n, n:]
    return 0.5 * (W + W.T)


@dataclass(frozen=True)
class LinearSlew:
    """The minimum-energy linear maneuver; evaluate with :meth:`state` and :meth:`control`.

    Attributes
    ----------
    lin : LinearModel
    actuators : list of int
    names : list of str
    duration : float, s
    x0, xT : (2n,) start and target states [phi, dphi/dt] (absolute relative angles, not
        deviations), rad and rad/s.
    lam : (2n,) costate lambda.
    R : (m, m) weight.
    cost : float
        Minimum of int u^T R u dt (N^2 m^2 s when R = I).
    """

    lin: LinearModel
    actuators: list[int]
    names: list[str]
    duration: float
    x0: np.ndarray
    xT: np.ndarray
    lam: np.ndarray
    R: np.ndarray
    cost: float
    A: np.ndarray
    B: np.ndarray

    def _eq(self) -> np.ndarray:
        return _equilibrium(self.lin)

    def _flow(self, t: np.ndarray) -> np.ndarray:
        """[x - x_eq, p](t) with p = exp(A^T (T - t)) lambda, from z' = [[A, BRB], [0, -A^T]] z
        (one batched matrix exponential for all times)."""
        n2 = self.A.shape[0]
        BRB = self.B @ np.linalg.solve(self.R, self.B.T)
        H = np.block([[self.A, BRB], [np.zeros((n2, n2)), -self.A.T]])
        z0 = np.concatenate([self.x0 - self._eq(), linalg.expm(self.A.T * self.duration)
                             @ self.lam])
        d = np.diff(t)
        if t.size > 2 and np.allclose(d, d[0], rtol=1e-12, atol=0.0):
            # a uniform grid: z(t0 + k h) = expm(H h)^k z(t0), two exponentials in all
            step = linalg.expm(H * d[0])
            out = np.empty((t.size, 2 * n2))
            out[0] = linalg.expm(H * t[0]) @ z0
            for k in range(1, t.size):
                out[k] = step @ out[k - 1]
            return out
        return linalg.expm(H[None, :, :] * t[:, None, None]) @ z0

    def control(self, t: np.ndarray | float) -> np.ndarray:
        """u(t) = R^-1 B^T exp(A^T (T - t)) lambda, shape (..., m), N m."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n2 = self.A.shape[0]
        p = self._flow(t)[:, n2:]
        return p @ np.linalg.solve(self.R, self.B.T).T

    def state(self, t: np.ndarray | float) -> np.ndarray:
        """x(t) = [phi, dphi/dt], shape (..., 2n), rad and rad/s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n2 = self.A.shape[0]
        return self._flow(t)[:, :n2] + self._eq()


def _equilibrium(lin: LinearModel) -> np.ndarray:
    """The state the linear model is about: [phi_eq, 0]; for the three-dimensional model, whose
    minimal coordinates are deviations from its equilibrium (rotation vectors, hinge angle
    changes), zero."""
    if lin.is_spatial:
        return np.zeros(2 * lin.n)
    return np.concatenate([lin.phi_eq, np.zeros(lin.n)])


def min_energy_slew(lin: LinearModel, phi_start: np.ndarray, phi_target: np.ndarray,
                    duration: float, actuators: Sequence[str | int] | str | None = None,
                    R: np.ndarray | None = None, dphi_start: np.ndarray | None = None,
                    dphi_target: np.ndarray | None = None) -> LinearSlew:
    """Closed-form minimum-energy maneuver of the linear model (controllability Gramian).

    Parameters
    ----------
    lin : LinearModel
    phi_start, phi_target : (n,) relative angles, rad; for a three-dimensional model the
        minimal coordinates x (rotation vectors of B0 and ball joints about the equilibrium,
        hinge angle changes), rad.
    duration : float
        T, s.
    actuators : see :func:`chainsat.control.statespace.resolve_actuators`.
    R : (m, m) array, optional
        Torque weight (default identity: integral of the sum of squared torques).
    dphi_start, dphi_target : (n,) rates, rad/s (default rest).

    Returns
    -------
    LinearSlew
        Raises ModelError if the target is not reachable from the actuators (singular Gramian
        along the requested change).
    """
    if not (np.isfinite(duration) and duration > 0):
        raise ModelError("duration", duration, "must be > 0 s")
    idx = resolve_actuators(lin, actuators)
    n = lin.n
    A, B = lin.state_matrices()
    B = B[:, idx]
    R = np.eye(len(idx)) if R is None else np.asarray(R, dtype=float)
    zero = np.zeros(n)
    x0 = np.concatenate([phi_start, zero if dphi_start is None else dphi_start])
    xT = np.concatenate([phi_target, zero if dphi_target is None else dphi_target])
    eq = _equilibrium(lin)
    W = gramian(A, B @ np.linalg.solve(R, B.T), duration)
    d = (xT - eq) - linalg.expm(A * duration) @ (x0 - eq)
    # Scale rates by T so that angle and rate rows of W are commensurate before solving.
    S = np.diag(np.concatenate([np.ones(n), np.full(n, duration)]))
    Ws = S @ W @ S
    lam_s, *_ = np.linalg.lstsq(Ws, S @ d, rcond=1e-12)
    resid = np.abs(Ws @ lam_s - S @ d).max()
    if resid > 1e-6 * max(np.abs(S @ d).max(), 1e-300):
        raise ModelError("target", np.degrees(phi_target).round(4).tolist(),
                         "not reachable from actuators "
                         f"{[input_names(lin)[k] for k in idx]} in the linear model "
                         "(uncontrollable direction; see chainsat.control.controllability)")
    lam = S @ lam_s
    cost = float(d @ lam)
    return LinearSlew(lin, idx, [input_names(lin)[k] for k in idx], float(duration),
                      x0, xT, lam, R, cost, A, B)


def min_peak_ratio(lin: LinearModel, phi_start: np.ndarray, phi_target: np.ndarray,
                   duration: float, actuators: Sequence[int], limits: np.ndarray,
                   intervals: int = 40) -> float:
    """Least max_a |u_a| / limit_a over rest-to-rest slews of the linear model (an LP).

    Torques linear between ``intervals`` equal steps (as in the maneuver transcription),
    discretized exactly (first-order hold by Van Loan's block exponential); the final state is
    an equality, the peak ratio s is minimized subject to |u_a,k| <= s limit_a. A value <= 1
    means the linear model can do the slew within the limits in that time. Actuators whose
    limit is infinite are free (no bound, outside the ratio).
    """
    from scipy.optimize import linprog

    n = lin.n
    A, B = lin.state_matrices()
    B = B[:, list(actuators)]
    m = B.shape[1]
    h = duration / intervals
    big = np.zeros((2 * n + 2 * m, 2 * n + 2 * m))
    big[:2 * n, :2 * n] = A * h
    big[:2 * n, 2 * n:2 * n + m] = B * h
    big[2 * n:2 * n + m, 2 * n + m:] = np.eye(m)
    F = linalg.expm(big)
    Phi, G0, G1 = F[:2 * n, :2 * n], F[:2 * n, 2 * n:2 * n + m], F[:2 * n, 2 * n + m:]
    # x_(k+1) = Phi x_k + (G0 - G1) u_k + G1 u_(k+1); collect x_K = Phi^K d0 + sum_k C_k u_k
    C = np.zeros((2 * n, m * (intervals + 1)))
    P = np.eye(2 * n)  # Phi^(K-1-k), built from the last step backwards
    for k in range(intervals - 1, -1, -1):
        C[:, m * k:m * (k + 1)] += P @ (G0 - G1)
        C[:, m * (k + 1):m * (k + 2)] += P @ G1
        P = P @ Phi
    eq = np.concatenate([lin.phi_eq, np.zeros(n)])
    x0 = np.concatenate([phi_start, np.zeros(n)]) - eq
    xT = np.concatenate([phi_target, np.zeros(n)]) - eq
    rhs = xT - P @ x0
    # scale the rate rows by the duration, and the torques by their limits
    S = np.concatenate([np.ones(n), np.full(n, duration)])
    L = np.tile(np.asarray(limits, float), intervals + 1)
    # an actuator without a limit is free: unscaled and outside the peak constraint
    limited = np.isfinite(L)
    L = np.where(limited, L, 1.0)
    nu = L.size
    c = np.zeros(nu + 1)
    c[-1] = 1.0
    A_eq = np.hstack([S[:, None] * C * L[None, :], np.zeros((2 * n, 1))])
    eye = np.eye(nu)[limited]
    peak = -np.ones((eye.shape[0], 1))
    A_ub = np.vstack([np.hstack([eye, peak]), np.hstack([-eye, peak])])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(2 * eye.shape[0]), A_eq=A_eq, b_eq=S * rhs,
                  bounds=[(None, None)] * nu + [(0, None)], method="highs")
    return float(res.x[-1]) if res.status == 0 else math.inf


def min_duration_within_limits(lin: LinearModel, phi_start: np.ndarray,
                               phi_target: np.ndarray, actuators: Sequence[int],
                               limits: np.ndarray, duration: float,
                               intervals: int = 40) -> float:
    """Shortest T with :func:`min_peak_ratio` <= 1, by doubling then bisection (1 % of T).

    The linear model's answer: below it the linear model cannot make the slew within the
    limits; the exact model may need more (check it by solving the maneuver there).
    """
    lo, hi = 0.0, float(duration)
    for _ in range(20):
        if min_peak_ratio(lin, phi_start, phi_target, hi, actuators, limits, intervals) <= 1:
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.inf
    while hi - lo > 0.01 * hi:
        mid = 0.5 * (lo + hi)
        ok = min_peak_ratio(lin, phi_start, phi_target, mid, actuators, limits, intervals) <= 1
        lo, hi = (lo, mid) if ok else (mid, hi)
    return hi
