"""Flexible appendages in the linear model: hybrid coordinates (rigid chain plus cantilever modes).

A flexible body B_n (:class:`~chainsat.model.Flex`) deforms by ``u(r) = Phi(r) eta`` in its
own frame, ``Phi`` the mass-normalized modes of the body clamped at its inboard hinge O_n
(cantilevered, hinge-fixed modes: Likins' hybrid coordinates; Hablani's hinges-locked
appendage modes). To second order in the small quantities the kinetic energy of the body is
that of the rigid body plus

    v_O . R P eta'  +  w . R H eta'  +  1/2 eta'^T eta',

with v_O the velocity of O_n, w the body's angular velocity, R its attitude, and the modal
momentum coefficients (participation matrices) ``P = int phi dm`` (translation) and
``H = int r x phi dm`` (rotation about O_n, r from O_n), whose columns are the modes'. The
strain energy is ``1/2 eta^T diag(omega_i^2) eta`` and modal damping adds ``2 zeta_i omega_i``.

The composite mass centre follows the orbit (as in the rigid model): the deformation moves
mass by ``R P eta``, so the whole chain shifts by ``-R P eta / m`` (m the total mass).
Condensing that translation out of the kinetic energy (its momentum is zero) subtracts
``Q^T Q / m`` from the elastic block, ``Q = [R_n P_n ...]`` (3, all modes); the rigid-elastic
block needs no correction because the rigid Jacobians are already relative to the composite
mass centre (their mass-weighted sum is zero).

Order of approximation: linear in eta and in the rigid perturbations; the orbital-rate terms
of the elastic coordinates (gravity-gradient stiffness of the deformation, Coriolis coupling
with the orbital rate, centrifugal stiffening) are dropped. They are of relative order
``(Omega / omega_i)^2`` on the frequencies (Omega the orbital rate, omega_i the cantilever
frequency). The nonlinear simulation does not carry eta yet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import Body, Spacecraft

#: The generated beam's closed form: the roots of cos x + 1/cosh x = 0 (cosh x cos x = -1)
#: are found to this absolute tolerance.
_ROOT_TOL = 1e-14


def cantilever_roots(n: int) -> np.ndarray:
    """beta_i L of the first ``n`` modes of a uniform Euler-Bernoulli cantilever.

    The roots of the frequency equation ``cosh x cos x = -1``, written
    ``cos x + 1 / cosh x = 0`` (no overflow), one in each interval ((i - 1) pi, i pi),
    found by Newton's method from ``(i - 1/2) pi`` and kept in the interval by bisection.

    Parameters
    ----------
    n : int
        Number of modes.

    Returns
    -------
    (n,) array
        1.8751, 4.6941, 7.8548, ...
    """
    out = np.empty(n)
    for i in range(1, n + 1):
        lo, hi = (i - 1) * np.pi, i * np.pi
        flo = np.cos(lo) + 1.0 / np.cosh(lo)
        x = (i - 0.5) * np.pi
        for _ in range(200):
            f = np.cos(x) + 1.0 / np.cosh(x)
            if (f > 0) == (flo > 0):
                lo = x
            else:
                hi = x
            df = -np.sin(x) - np.tanh(x) / np.cosh(x)
            step = x - f / df if df != 0.0 else 0.5 * (lo + hi)
            x_new = step if lo < step < hi else 0.5 * (lo + hi)
            if abs(x_new - x) < _ROOT_TOL:
                x = x_new
                break
            x = x_new
        out[i - 1] = x
    return out


def _sigma(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sigma = (sinh b - sin b) / (cosh b + cos b) and 1 - sigma without cancellation."""
    eb = np.exp(-b)
    den = 1.0 + eb**2 + 2.0 * eb * np.cos(b)  # 2 e^-b (cosh b + cos b)
    one_minus = 2.0 * eb * (eb + np.cos(b) + np.sin(b)) / den
    return 1.0 - one_minus, one_minus


def beam_shapes(beam, mass: float, x: np.ndarray) -> np.ndarray:
    """Mass-normalized cantilever deflections phi_i(x) of a uniform beam, (n_modes, len(x)).

    ``phi = A [cosh bx - cos bx - sigma (sinh bx - sin bx)]`` with ``A = 1 / sqrt(m)``
    (``int_0^L psi^2 dx = L``), written with decaying exponentials so that high modes keep
    their precision. Deflection along ``bending_axis x e`` (e the beam's axis).

    Parameters
    ----------
    beam : Beam
    mass : float
        The beam's mass, kg.
    x : array
        Stations from the clamped end, m (0 <= x <= length).
    """
    b = cantilever_roots(beam.modes)[:, None] / beam.length
    sigma, one_minus = _sigma(b * beam.length)
    bx = b * np.asarray(x, float)[None, :]
    # cosh bx - sigma sinh bx = (1 + sigma)/2 e^-bx + (1 - sigma)/2 e^bx
    hyper = 0.5 * (1.0 + sigma) * np.exp(-bx) + 0.5 * one_minus * np.exp(bx)
    return (hyper - np.cos(bx) + sigma * np.sin(bx)) / np.sqrt(mass)


@dataclass(frozen=True)
class ModalData:
    """The elastic data of one body in its frame (SI units).

    Attributes
    ----------
    body : str
    omega : (n_modes,) array
        Cantilever frequencies, rad/s.
    zeta : (n_modes,) array
        Modal damping ratios.
    P : (3, n_modes) array
        Translation participation int phi dm, kg^(1/2).
    H : (3, n_modes) array
        Rotation participation about the inboard hinge int r x phi dm, kg^(1/2) m.
    """

    body: str
    omega: np.ndarray
    zeta: np.ndarray
    P: np.ndarray
    H: np.ndarray

    @property
    def effective_mass(self) -> np.ndarray:
        """Modal effective masses P_i P_i^T summed over the modes, (3, 3), kg."""
        return self.P @ self.P.T

    @property
    def effective_inertia(self) -> np.ndarray:
        """Modal effective inertias about the hinge H_i H_i^T summed over the modes, kg m^2."""
        return self.H @ self.H.T


def modal_data(body: Body) -> ModalData:
    """The cantilever modes of a flexible body: its modal data, or its generated beam's.

    For a beam of length L, bending stiffness EI and mass m (mass per length mu = m / L) along
    e = c / |c| bending about a (deflection d = a x e), mode i has
    ``omega_i = (beta_i L)^2 sqrt(EI / (mu L^4))``,
    ``P_i = sqrt(m) 2 sigma_i / (beta_i L) d`` and ``H_i = sqrt(m) L 2 / (beta_i L)^2 a``
    (the integrals ``int_0^L psi = 2 sigma / beta``, ``int_0^L x psi = 2 / beta^2`` of the
    unnormalized shape).
    """
    flex = body.flex
    if flex is None:
        raise ModelError(f"{body.name}.flex", None, "this body is rigid")
    zeta = flex.damping_ratios
    if flex.beam is None:
        return ModalData(body.name, 2.0 * np.pi * np.array(flex.frequencies_hz), zeta,
                         np.array(flex.translation), np.array(flex.rotation))
    beam = flex.beam
    L, m = beam.length, body.mass
    bl = cantilever_roots(beam.modes)
    sigma, _ = _sigma(bl)
    e = np.array(body.c) / np.linalg.norm(body.c)
    a = np.array(beam.bending_axis)
    d = np.cross(a, e)
    omega = bl**2 * np.sqrt(beam.EI / (m / L * L**4))
    P = np.sqrt(m) * np.outer(d, 2.0 * sigma / bl)
    H = np.sqrt(m) * L * np.outer(a, 2.0 / bl**2)
    return ModalData(body.name, omega, zeta, P, H)


GROUPS = ("attitude", "hinge", "elastic")


@dataclass(frozen=True)
class FlexibleLinearModel:
    """``M z'' + (C + G) z' + K z = B u`` in hybrid coordinates z = [x, eta].

    x are the rigid model's minimal coordinates (B0's attitude, then the hinge coordinates),
    eta the elastic coordinates of each flexible body in turn.

    Attributes
    ----------
    dof_names : list of str
        ``rot[B0].x`` .., ``q[hinge].q1`` .., ``eta[body].1`` ..
    groups : list of str
        Per coordinate "attitude", "hinge" or "elastic".
    omega : float
        Orbital rate, rad/s.
    M, C, G, K : (n, n) arrays
        Mass, damping, gyroscopic and stiffness matrices (SI: kg m^2, kg^(1/2) m, 1, ...).
    B : (n, n_u) array
        Inputs of the rigid model (body and hinge torques); none acts on eta.
    input_names : list of str
    modal : tuple of ModalData
        The flexible bodies' modal data.
    hinges_locked : bool
        Whether the hinge coordinates have been removed (:meth:`locked`).
    """

    dof_names: list[str]
    groups: list[str]
    omega: float
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    B: np.ndarray
    input_names: list[str]
    modal: tuple[ModalData, ...]
    hinges_locked: bool = False

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return self.M.shape[0]

    def __repr__(self) -> str:
        count = {g: self.groups.count(g) for g in GROUPS}
        return (f"FlexibleLinearModel({self.n} dof: {count['attitude']} attitude, "
                f"{count['hinge']} hinge, {count['elastic']} elastic"
                + (", hinges locked" if self.hinges_locked else "") + ")")

    def select(self, keep: np.ndarray) -> FlexibleLinearModel:
        """The model restricted to the coordinates ``keep`` (the others held at zero)."""
        keep = np.asarray(keep, int)
        sub = np.ix_(keep, keep)
        return FlexibleLinearModel([self.dof_names[i] for i in keep],
                                   [self.groups[i] for i in keep], self.omega, self.M[sub],
                                   self.C[sub], self.G[sub], self.K[sub], self.B[keep],
                                   list(self.input_names), self.modal,
                                   self.hinges_locked)

    def locked(self) -> FlexibleLinearModel:
        """The hinges-locked model: the hinge coordinates removed (held at equilibrium)."""
        keep = [i for i, g in enumerate(self.groups) if g != "hinge"]
        out = self.select(np.array(keep))
        return FlexibleLinearModel(out.dof_names, out.groups, out.omega, out.M, out.C, out.G,
                                   out.K, out.B, out.input_names, out.modal, True)

    def state_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """First-order (A, B) for the state [z, z']."""
        n = self.n
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ self.K, -Minv @ (self.C + self.G)]])
        return A, np.vstack([np.zeros_like(self.B), Minv @ self.B])


def hybrid_matrices(M: np.ndarray, C: np.ndarray, G: np.ndarray, K: np.ndarray,
                Jw: np.ndarray, Jv: np.ndarray, R: np.ndarray, c: np.ndarray,
                total_mass: float, flexible: list[int], data: list[ModalData]
                ) -> tuple[np.ndarray, ...]:
    """Append the elastic coordinates to a rigid linear model (the hybrid coordinates).

    Parameters
    ----------
    M, C, G, K : (nv, nv) arrays
        The rigid model in the speeds x'.
    Jw, Jv : (n, 3, nv) arrays
        Each body's angular-velocity and mass-centre-velocity Jacobians (F_t components,
        mass centres relative to the composite mass centre).
    R : (n, 3, 3) array
        Each body's attitude in F_t at the equilibrium.
    c : (n, 3) array
        Each body's c (inboard hinge to mass centre), body frame, m.
    total_mass : float
        m, kg.
    flexible : list of int
        Indices of the flexible bodies, in the order of ``data``.
    data : list of ModalData

    Returns
    -------
    M, C, G, K : (nv + n_eta, nv + n_eta) arrays
    """
    nv = M.shape[0]
    ne = sum(len(d.omega) for d in data)
    N = nv + ne
    Mf, Cf, Gf, Kf = (np.zeros((N, N)) for _ in range(4))
    Mf[:nv, :nv], Cf[:nv, :nv], Gf[:nv, :nv], Kf[:nv, :nv] = M, C, G, K
    Q = np.zeros((3, ne))
    col = nv
    for k, d in zip(flexible, data, strict=True):
        nm = len(d.omega)
        s = slice(col, col + nm)
        RP, RH = R[k] @ d.P, R[k] @ d.H
        # the inboard hinge moves with v_O = v_c - w x (R c) = Jv + [R c]x Jw
        rc = R[k] @ c[k]
        skew = np.array([[0.0, -rc[2], rc[1]], [rc[2], 0.0, -rc[0]],
                         [-rc[1], rc[0], 0.0]])
        JO = Jv[k] + skew @ Jw[k]
        coupling = JO.T @ RP + Jw[k].T @ RH
        Mf[:nv, s] = coupling
        Mf[s, :nv] = coupling.T
        Mf[s, s] = np.eye(nm)
        Kf[s, s] = np.diag(d.omega**2)
        Cf[s, s] = np.diag(2.0 * d.zeta * d.omega)
        Q[:, col - nv:col - nv + nm] = RP
        col += nm
    # the composite mass centre stays on its orbit: condense the chain's translation
    Mf[nv:, nv:] -= Q.T @ Q / total_mass
    return 0.5 * (Mf + Mf.T), Cf, Gf, Kf


def flexible_linear_model(sc: Spacecraft, warn: bool = True) -> FlexibleLinearModel:
    """The hybrid-coordinate linear model of a spacecraft about its equilibrium.

    The rigid part is the three-dimensional linear model
    (:func:`chainsat.dynamics.linearization.linearize_spatial`); each flexible body's
    cantilever modes are appended with :func:`hybrid_matrices`. A rigid spacecraft gives its
    rigid model in this form.

    Parameters
    ----------
    sc : Spacecraft
        On a circular orbit.
    warn : bool
        Warnings of the rigid linearization (non-equilibrium, static instability).
    """
    from .linearization import linearize_spatial, require_circular
    from .spatial_model import SpatialModel, positions

    require_circular(sc)
    lin = linearize_spatial(sc, warn)
    model = SpatialModel.from_spacecraft(sc)
    R, _, _ = positions(model, lin.state_eq)
    Jw, Jv = lin.body_jacobians
    flexible = [k for k, b in enumerate(sc.bodies) if b.flex is not None]
    data = [modal_data(sc.bodies[k]) for k in flexible]
    c = np.array([b.c for b in sc.bodies])
    M, C, G, K = hybrid_matrices(lin.M, lin.C, lin.G, lin.K, Jw, Jv, R, c,
                                 float(sum(b.mass for b in sc.bodies)), flexible, data)
    names = list(lin.dof_names)
    groups = ["attitude"] * 3 + ["hinge"] * (len(names) - 3)
    for d in data:
        names += [f"eta[{d.body}].{i + 1}" for i in range(len(d.omega))]
        groups += ["elastic"] * len(d.omega)
    B = np.vstack([lin.B, np.zeros((len(names) - lin.n, lin.B.shape[1]))])
    return FlexibleLinearModel(names, groups, lin.omega, M, C, G, K, B,
                               list(lin.input_names), tuple(data))
