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
        return np.concatenate([self.lin.phi_eq, np.zeros(self.lin.n)])

    def control(self, t: np.ndarray | float) -> np.ndarray:
        """u(t), shape (..., m), N m."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        Rinv_Bt = np.linalg.solve(self.R, self.B.T)
        out = np.array([Rinv_Bt @ linalg.expm(self.A.T * (self.duration - tk)) @ self.lam
                        for tk in t])
        return out

    def state(self, t: np.ndarray | float) -> np.ndarray:
        """x(t) = [phi, dphi/dt], shape (..., 2n), rad and rad/s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        BRB = self.B @ np.linalg.solve(self.R, self.B.T)
        d0 = self.x0 - self._eq()
        out = []
        for tk in t:
            W = gramian(self.A, BRB, tk)
            out.append(linalg.expm(self.A * tk) @ d0
                       + W @ linalg.expm(self.A.T * (self.duration - tk)) @ self.lam)
        return np.array(out) + self._eq()


def min_energy_slew(lin: LinearModel, phi_start: np.ndarray, phi_target: np.ndarray,
                    duration: float, actuators: Sequence[str | int] | str | None = None,
                    R: np.ndarray | None = None, dphi_start: np.ndarray | None = None,
                    dphi_target: np.ndarray | None = None) -> LinearSlew:
    """Closed-form minimum-energy maneuver of the linear model (controllability Gramian).

    Parameters
    ----------
    lin : LinearModel
    phi_start, phi_target : (n,) relative angles, rad.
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
    idx = resolve_actuators(lin.body_names, actuators)
    n = lin.n
    A, B = lin.state_matrices()
    B = B[:, idx]
    R = np.eye(len(idx)) if R is None else np.asarray(R, dtype=float)
    zero = np.zeros(n)
    x0 = np.concatenate([phi_start, zero if dphi_start is None else dphi_start])
    xT = np.concatenate([phi_target, zero if dphi_target is None else dphi_target])
    eq = np.concatenate([lin.phi_eq, zero])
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
                         f"{[input_names(lin.body_names)[k] for k in idx]} in the linear model "
                         "(uncontrollable direction; see chainsat.control.controllability)")
    lam = S @ lam_s
    cost = float(d @ lam)
    return LinearSlew(lin, idx, [input_names(lin.body_names)[k] for k in idx], float(duration),
                      x0, xT, lam, R, cost, A, B)
