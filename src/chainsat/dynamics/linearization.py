"""Linearization of the equations about an equilibrium: M, C, G, K and the inputs.

The linear model is the same equations as the nonlinear ones, so it lives with them: the planar
chain's (:func:`linearize_planar`) and the three-dimensional one's (:func:`linearize_spatial`),
each reached through :meth:`chainsat.dynamics.system.Dynamics.linearize`; the public entry is
:func:`chainsat.linearize`.

The linear model is built from the first-principles equations (:mod:`chainsat.dynamics.exact`)
in the paper's relative angles phi, so that about phi = 0 with mass centres on the local
vertical it is Eq. (57a), ``M phi'' + 3 Omega^2 K phi = G_E + G_H``, extended with hinge
dampers (C), the gyroscopic matrix (G, zero on the vertical, Eq. 44) and hinge springs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import NonEquilibriumWarning, UnstableConfigurationWarning, name_bodies
from ..errors import warn as issue_warning
from ..hooks import call
from ..model import Spacecraft
from . import exact


def eigh_pair(K: np.ndarray, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of ``K x = w^2 M x`` (K symmetric, M symmetric positive definite).

    The Cholesky reduction LAPACK's ``sygvd`` uses, in numpy alone, so the modal path does not
    import SciPy (about 0.3 s).

    Parameters
    ----------
    K, M : (n, n) arrays
        Stiffness (symmetric) and mass (symmetric positive definite) matrices.

    Returns
    -------
    w2 : (n,) array
        Eigenvalues w^2, ascending.
    X : (n, n) array
        Eigenvectors in columns, M-orthonormal (``X^T M X = I``), as
        :func:`scipy.linalg.eigh` returns them.
    """
    L = np.linalg.cholesky(M)
    Linv = np.linalg.solve(L, np.eye(L.shape[0]))
    A = Linv @ K @ Linv.T
    w2, y = np.linalg.eigh(0.5 * (A + A.T))
    return w2, Linv.T @ y


def _deg(x: float) -> str:
    """An angle in degrees to six significant digits: a small offset keeps its digits
    (5.61234e-06, not -0.0000), an exact zero prints 0."""
    return format(float(x) + 0.0, ".6g")


def _moved(*groups: np.ndarray) -> list[np.ndarray]:
    """The angles with round-off (below 1e-9 of the largest) set to 0: what moved."""
    top = max((float(np.max(np.abs(g))) for g in groups if len(g)), default=0.0)
    return [np.where(np.abs(g) <= 1e-9 * top, 0.0, g) for g in groups]


def _angles(names: list[str], deg: np.ndarray) -> str:
    """The angles of a short chain in full, of a long one by their largest."""
    (deg,) = _moved(np.asarray(deg, dtype=float))
    if len(names) <= 6:
        return "[" + ", ".join(_deg(x) for x in deg) + "]"
    k = int(np.argmax(np.abs(deg)))
    return f"(largest |phi| {_deg(abs(deg[k]))} deg, at {names[k]})"


@dataclass(frozen=True)
class LinearModel:
    """Second-order linear model ``M x'' + (C + G) x' + K x = B u`` in relative angles.

    Attributes
    ----------
    body_names : list of str
    omega : float
        Orbital rate, rad/s.
    phi_eq : (n,) array
        Equilibrium relative angles about which the model is linear, rad.
    M : (n, n) mass matrix, kg m^2 (the paper's I'^33 at phi_eq, Eq. 46).
    C : (n, n) hinge damping, N m s/rad.
    G : (n, n) gyroscopic matrix 2 Omega T^T P' T, antisymmetric, N m s/rad.
    K : (n, n) total stiffness, N m/rad: gravity gradient (3 Omega^2 K_paper) plus springs.
    K_gravity : (n, n) gravity-gradient part of K.
    B : (n, n + n - 1) input matrix for u = [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)], N m.
    masses, I33, cm_vectors : arrays for the modal energy shares (optional).
    """

    body_names: list[str]
    omega: float
    phi_eq: np.ndarray
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    K_gravity: np.ndarray
    B: np.ndarray
    masses: np.ndarray | None = None
    I33: np.ndarray | None = None
    cm_vectors: np.ndarray | None = None
    #: Three-dimensional models: names of the minimal coordinates x, the equilibrium state
    #: (layout of :mod:`chainsat.dynamics.coordinates`), names of the inputs, and each body's
    #: angular and mass-centre velocity Jacobians and central inertia in F_t (energy shares).
    dof_names: list[str] | None = None
    state_eq: np.ndarray | None = None
    spatial_inputs: list[str] | None = None
    body_jacobians: tuple[np.ndarray, np.ndarray] | None = None
    inertia_eq: np.ndarray | None = None

    @property
    def is_spatial(self) -> bool:
        """Whether this is the three-dimensional linear model (minimal coordinates x)."""
        return self.state_eq is not None

    @property
    def n(self) -> int:
        """Number of degrees of freedom (bodies)."""
        return self.M.shape[0]

    @property
    def K_paper(self) -> np.ndarray:
        """The paper's stiffness K of Eqs. (55), (57a): K_gravity / (3 Omega^2), kg m^2."""
        return self.K_gravity / (3.0 * self.omega**2)

    @property
    def input_names(self) -> list[str]:
        """Names of the inputs u: body torques then hinge torques."""
        if self.spatial_inputs is not None:
            return list(self.spatial_inputs)
        names = [f"G_E[{b}]" for b in self.body_names]
        names += [f"G_H[{self.body_names[k - 1]}-{self.body_names[k]}]"
                  for k in range(1, self.n)]
        return names

    def __repr__(self) -> str:
        names = self.dof_names or self.body_names
        about = ("the vertical (phi_eq = 0)" if not np.any(self.phi_eq)
                 else "phi_eq_deg = " + np.array2string(np.degrees(self.phi_eq), precision=3))
        kmin = float(np.linalg.eigvalsh(0.5 * (self.K + self.K.T))[0])
        return (f"LinearModel({self.n} dof {names[0]}..{names[-1]}, about {about}; "
                f"Omega = {self.omega:.4e} rad/s; lowest eigenvalue of K {kmin:.4g} N m/rad: "
                + ("statically stable" if kmin > 0 else "NOT statically stable") + ")")

    def _repr_html_(self) -> str:
        from .. import display as d

        names = self.dof_names or self.body_names
        matrix = [(b, *(d.number(x) for x in row)) for b, row in zip(names, self.M,
                                                                      strict=True)]
        stiff = [(b, *(d.number(x) for x in row)) for b, row in zip(names, self.K_paper,
                                                                     strict=True)]
        return d.block(
            "LinearModel  M x'' + (C + G) x' + K x = B u",
            d.text(repr(self)),
            d.table(["", *names], matrix, "mass matrix M = I'^33 (Eq. 46), kg m^2"),
            d.table(["", *names], stiff, "stiffness K (Eq. 55; physical = 3 Omega^2 K), kg m^2"),
            self.modes()._repr_html_())

    def is_statically_stable(self) -> bool:
        """True if K is positive definite (beyond round-off: a neutral direction, such as a
        body with I11 = I22 free in pitch, is not statically stable)."""
        ev = np.linalg.eigvalsh(0.5 * (self.K + self.K.T))
        return bool(ev[0] > 1e-12 * max(float(np.max(np.abs(ev))), np.finfo(float).tiny))

    def modes(self):
        """Modal analysis; see :func:`chainsat.modal.modes`."""
        return call("modes", self, self.masses, self.I33, self.cm_vectors)

    def to_statespace(self, actuators: object = "all", outputs: str = "both"):
        """python-control StateSpace with named signals; see chainsat.control.statespace."""
        return call("to_statespace", self, actuators, outputs)

    def state_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """First-order (A, B) for the state x = [phi, dphi/dt] (SI units)."""
        n = self.n
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ self.K, -Minv @ (self.C + self.G)]])
        Bs = np.vstack([np.zeros_like(self.B), Minv @ self.B])
        return A, Bs


def _gravity_phi(phi: np.ndarray, model: exact.PlanarModel, T: np.ndarray,
                 k: np.ndarray) -> np.ndarray:
    return T.T @ exact.gravity_torque_gradient(model, T @ phi) + k * phi


def equilibrium(sc: Spacecraft, guess: np.ndarray | None = None) -> np.ndarray:
    """Relative angles of a stable equilibrium of the chain in the orbiting frame (rad).

    Minimizes the potential V(T phi) + 1/2 sum k_n phi_n^2 from ``guess`` (default phi = 0)
    with a trust-region Newton method (exact gradient and Hessian), so the result is a
    minimum of the potential where one exists nearby.

    Raises
    ------
    RuntimeError
        If the search does not converge, or the Hessian of the potential is singular on the
        way (a direction without restoring torque).
    """
    from scipy import optimize  # only here: it costs ~0.1 s to import

    arrays = sc.arrays
    model = exact.PlanarModel.from_arrays(arrays)
    T = exact.relative_to_absolute(arrays.n)
    x0 = np.zeros(arrays.n) if guess is None else np.asarray(guess, float)
    scale = _torque_scale(sc)

    def fun(phi: np.ndarray) -> float:
        return (exact.potential(model, T @ phi) + 0.5 * float(arrays.k @ phi**2)) / scale

    def jac(phi: np.ndarray) -> np.ndarray:
        return _gravity_phi(phi, model, T, arrays.k) / scale

    def hess(phi: np.ndarray) -> np.ndarray:
        return (T.T @ exact.potential_hessian(model, T @ phi) @ T + np.diag(arrays.k)) / scale

    try:
        sol = optimize.minimize(fun, x0, jac=jac, hess=hess, method="trust-exact",
                                options={"gtol": 1e-14})
        phi = sol.x
        for _ in range(5):  # Newton polish to round-off
            if not np.any(jac(phi)):  # already exact (a flat potential has H singular)
                break
            phi = phi - np.linalg.solve(hess(phi), jac(phi))
    except np.linalg.LinAlgError as err:
        raise RuntimeError(f"equilibrium search failed: the Hessian of the potential is "
                           f"singular ({err}): some direction has no restoring torque") from None
    if np.max(np.abs(jac(phi))) > 1e-10:
        raise RuntimeError(f"equilibrium search failed: {sol.message}")
    phi[np.abs(phi) < 1e-14] = 0.0  # round-off residue (e.g. 1e-78) is not an angle
    # without a spring the potential is 2 pi-periodic in an angle: report it in (-pi, pi]
    turned = (np.asarray(arrays.k) == 0.0) & ~((phi > -np.pi) & (phi <= np.pi))
    phi[turned] = np.pi - (np.pi - phi[turned]) % (2.0 * np.pi) + 0.0
    return phi


def _torque_scale(sc: Spacecraft) -> float:
    arrays = sc.arrays
    return 3.0 * arrays.omega**2 * float(np.max(arrays.I33) + np.sum(arrays.m) * (
        np.sum(np.abs(arrays.l)) + np.sum(np.abs(arrays.c))) ** 2)


def require_circular(sc: Spacecraft) -> None:
    """Raise ModelError unless the orbit is circular (elsewhere there is no equilibrium)."""
    if not sc.orbit.is_circular:
        from ..errors import ModelError

        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "on an eccentric orbit the vertical is no equilibrium and there are "
                         "no modes; use the Floquet analysis (chainsat stability, "
                         "chainsat.floquet)")


def linearize_planar(sc: Spacecraft, phi: np.ndarray | None, warn: bool) -> LinearModel:
    """The planar linear model in relative angles (Eqs. 46, 57; see :func:`linearize`)."""
    arrays = sc.arrays
    n = arrays.n
    model = exact.PlanarModel.from_arrays(arrays)
    T = exact.relative_to_absolute(n)
    if phi is None:
        residual = _gravity_phi(np.zeros(n), model, T, arrays.k)
        if np.max(np.abs(residual)) > 1e-12 * _torque_scale(sc):
            phi_eq = equilibrium(sc)
            if warn:
                off = [b.name for b in sc.bodies
                       if b.l[1] != 0.0 or b.c[1] != 0.0 or b.inertia[0][1] != 0.0]
                where = name_bodies(off or sc.body_names)
                issue_warning(f"phi = 0 is not an equilibrium ({where} off the local "
                              "vertical); linearizing about the equilibrium phi_deg = "
                              f"{_angles(sc.body_names, np.degrees(phi_eq))} instead.",
                              NonEquilibriumWarning)
        else:
            phi_eq = np.zeros(n)
    else:
        phi_eq = np.asarray(phi, dtype=float)
    theta = T @ phi_eq
    terms = exact.planar_terms(model, theta, np.zeros(n))
    M = T.T @ terms.M @ T
    G = T.T @ terms.gyro @ T
    K_grav = T.T @ exact.potential_hessian(model, theta) @ T
    K = K_grav + np.diag(arrays.k)
    C = np.diag(arrays.d)
    B = np.hstack([T.T, np.eye(n)[:, 1:]])
    lin = LinearModel(sc.body_names, arrays.omega, phi_eq, 0.5 * (M + M.T), C,
                      0.5 * (G - G.T), 0.5 * (K + K.T), 0.5 * (K_grav + K_grav.T), B,
                      masses=np.array(arrays.m), I33=np.array(arrays.I33),
                      cm_vectors=exact.mass_centre_vectors(arrays.m, arrays.l, arrays.c))
    if warn and not lin.is_statically_stable():
        # The divergent direction is the lowest mode of K x = w^2 M x, as the verdict reports.
        w2, vec = eigh_pair(lin.K, lin.M)
        worst = np.abs(vec[:, 0]) / np.max(np.abs(vec[:, 0]))
        mostly = name_bodies([nm for nm, x in zip(sc.body_names, worst, strict=True) if x >= 0.5])
        if w2[0] < 0.0:
            how = (f"mode 1 diverges (e-folding in "
                   f"{lin.omega / (2 * np.pi * np.sqrt(-w2[0])):.3g} orbits)")
        else:
            how = "mode 1 is neutral (K singular: no restoring torque, it drifts)"
        issue_warning(f"stiffness K is not positive definite, so this attitude is statically "
                      f"unstable: {how}, mostly in the relative angles of {mostly}; unless "
                      "gyroscopic coupling or control holds it, the chain tumbles away.",
                      UnstableConfigurationWarning)
    return lin


def linearize_spatial(sc: Spacecraft, warn: bool) -> LinearModel:
    """The three-dimensional linear model (:mod:`chainsat.dynamics.spatial_linear`)."""
    from . import spatial_linear as sl
    from .spatial_model import SpatialModel, positions

    model = SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y_vertical, res = sl.equilibrium(model, max_iter=0)
    y_eq = y_vertical
    if res > 1e-12 * model.omega**2:
        y_eq, res = sl.equilibrium(model)
        if warn:
            from ..rotations import quat_to_euler321

            att = np.degrees(quat_to_euler321(y_eq[0:4]))
            coords = np.degrees(lay.hinge_coordinates(y_eq))
            att, coords = _moved(att, coords)
            issue_warning(
                "the vertical attitude is not an equilibrium (mass centres or products of "
                "inertia off the orbital axes); linearizing about the equilibrium found: "
                f"{sc.body_names[0]} "
                f"pitch/roll/yaw = [{', '.join(_deg(x) for x in att)}] deg, hinge "
                f"coordinates = [{', '.join(_deg(x) for x in coords)}] deg.",
                NonEquilibriumWarning)
    mats = sl.linear_matrices(model, y_eq)
    springs = np.zeros(lay.nv)
    for k, h in enumerate(sc.hinges, start=1):
        springs[lay.v_start[k] - lay.nq:lay.v_start[k] - lay.nq + h.ndof] = h.stiffness_per_dof()
    inputs = [f"G_E[{b}].{c}" for b in sc.body_names for c in "xyz"]
    inputs += [name.replace("dq[", "G_H[").replace("w[", "G_H[")
               for name in lay.speed_names()[3:]]
    C, _, _ = positions(model, y_eq)
    inertia_eq = np.einsum("kab,kbc,kdc->kad", C, np.array([b.inertia for b in sc.bodies]), C)
    lin = LinearModel(sc.body_names, model.omega, lay.hinge_coordinates(y_eq), mats["M"],
                      mats["D"], mats["G"], mats["K"], mats["K"] - np.diag(springs), mats["B"],
                      masses=np.array([b.mass for b in sc.bodies]),
                      dof_names=lay.minimal_names(), state_eq=y_eq, spatial_inputs=inputs,
                      body_jacobians=sl.body_jacobians(model, y_eq), inertia_eq=inertia_eq)
    if warn and not lin.is_statically_stable():
        issue_warning(
            "stiffness K of the three-dimensional model is not positive definite: the "
            "equilibrium is statically unstable in some direction; the modal verdict says "
            "whether gyroscopic coupling holds it (and whether it diverges or flutters).",
            UnstableConfigurationWarning)
    return lin
