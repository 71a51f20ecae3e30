"""The three-dimensional chain as a fixed model plus per-call data, and its friendly API.

:class:`SpatialModel` packs a :class:`~chainsat.model.Spacecraft` once into the plain arrays
of :mod:`chainsat.dynamics.articulated` (like Pinocchio's ``Model``); :class:`SpatialData`
holds the scratch of one evaluation (like ``Data``). :meth:`SpatialModel.rhs` is the hot
entry from Python (one compiled call of two arguments,
:func:`~chainsat.dynamics.articulated.rhs_at`); :func:`rhs`, :func:`jacobi_integral` and
:func:`hinge_loads` check shapes and call the kernels.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import Spacecraft
from . import articulated as ab
from .coordinates import KIND_CODE, StateLayout


@dataclass(frozen=True)
class SpatialModel:
    """Packed constant data of a three-dimensional chain (SI units, body frames).

    Attributes
    ----------
    layout : StateLayout
    ints, props : the kernel's packed integer and float columns.
    omega : float
        Orbital rate Omega, rad/s.
    """

    layout: StateLayout
    ints: np.ndarray
    props: np.ndarray
    omega: float

    @classmethod
    def from_spacecraft(cls, sc: Spacecraft) -> SpatialModel:
        """Pack ``sc``: full inertia tensors, all three components of l and c, hinge kinds."""
        layout = StateLayout.from_spacecraft(sc)
        n = layout.n
        ints = np.zeros((n, ab.NINT), dtype=np.int64)
        props = np.zeros((n, ab.NPROP))
        for k, body in enumerate(sc.bodies):
            ints[k, ab.KIND] = KIND_CODE[layout.kinds[k]]
            ints[k, ab.PARENT] = layout.parent[k]
            ints[k, ab.QS] = layout.q_start[k]
            ints[k, ab.QC] = layout.q_count[k]
            ints[k, ab.VS] = layout.v_start[k]
            ints[k, ab.VC] = layout.v_count[k]
            props[k, ab.P_M] = body.mass
            props[k, ab.P_I:ab.P_I + 9] = np.ravel(body.inertia)
            props[k, ab.P_L:ab.P_L + 3] = body.l
            props[k, ab.P_C:ab.P_C + 3] = body.c
            if k > 0:
                hinge = sc.hinges[k - 1]
                at = hinge.at if hinge.at is not None else sc.bodies[layout.parent[k]].l
                props[k, ab.P_AT:ab.P_AT + 3] = at
                props[k, ab.P_A:ab.P_A + 3] = layout.axes[k, 0]
                props[k, ab.P_B:ab.P_B + 3] = layout.axes[k, 1]
                props[k, ab.P_K:ab.P_K + hinge.ndof] = hinge.stiffness_per_dof()
                props[k, ab.P_D:ab.P_D + hinge.ndof] = hinge.damping_per_dof()
        ints.flags.writeable = False
        props.flags.writeable = False
        return cls(layout, ints, props, float(sc.orbit.rate))

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.layout.n

    def create_data(self, dtype: type = float) -> SpatialData:
        """Fresh scratch for one evaluation at a time (``complex`` for complex steps)."""
        n, nh = self.n, self.layout.nv - 3
        ws, IA = np.zeros((n, ab.NW), dtype=dtype), np.zeros((n, 36), dtype=dtype)
        tmp, out = np.zeros(ab.NTMP, dtype=dtype), np.zeros(self.layout.size, dtype=dtype)
        bt, ht = np.zeros((n, 3), dtype=dtype), np.zeros(nh, dtype=dtype)
        address, keep = 0, ()
        if out.dtype == np.float64:
            if not (self.ints.flags.c_contiguous and self.ints.dtype == np.int64
                    and self.ints.shape == (n, ab.NINT) and self.props.flags.c_contiguous
                    and self.props.dtype == np.float64 and self.props.shape == (n, ab.NPROP)):
                raise ValueError("ints and props must be C-contiguous (n, NINT) int64 and "
                                 "(n, NPROP) float64 arrays, as from_spacecraft packs them")
            # the hot entry's address table; the data object is frozen and keeps every
            # listed buffer alive, so the addresses stay valid while it exists
            omega = np.array([self.omega])
            table = np.zeros(ab.NTABLE, dtype=np.int64)
            table[ab.T_N], table[ab.T_SIZE], table[ab.T_NH] = n, self.layout.size, nh
            listed = ((ab.T_INTS, self.ints), (ab.T_PROPS, self.props), (ab.T_OMEGA, omega),
                      (ab.T_BT, bt), (ab.T_HT, ht), (ab.T_WS, ws), (ab.T_IA, IA),
                      (ab.T_TMP, tmp), (ab.T_OUT, out))
            for slot, arr in listed:
                table[slot] = arr.ctypes.data
            address = int(table.ctypes.data)
            keep = (table, *(arr for _, arr in listed))
        return SpatialData(ws, IA, tmp, out, bt, ht, self, address, keep)

    def rhs(self, y: np.ndarray, data: SpatialData) -> np.ndarray:
        """dy/dt of the three-dimensional chain, the hot entry from Python (as Pinocchio's
        ``aba(model, data, q, v, tau)``): one compiled call, nothing allocated.

        The same kernel as :func:`rhs` (all terms, O(N)), with the applied torques held in
        ``data.body_torque`` (n, 3) and ``data.hinge_torque`` (nv - 3,) (N m, set them in
        place; zero when made).

        Parameters
        ----------
        y : (nq + nv,) float array
            State in the layout of :mod:`chainsat.dynamics.coordinates`.
        data : SpatialData
            Made by this model's :meth:`create_data` (float, or ``complex`` for complex
            steps, which run the same kernel in Python).

        Returns
        -------
        (nq + nv,) array: ``data.out``, overwritten by the next call.
        """
        if data.model is not self:
            raise ValueError("data was not made by this model's create_data")
        address = data._address
        if address:
            ab.rhs_at(y, address)
        else:
            y = np.ascontiguousarray(y, dtype=data.out.dtype)
            if y.shape != data.out.shape:
                raise ValueError(f"y must have shape {data.out.shape}, got {y.shape}")
            ab.rhs.py_func(self.ints, self.props, self.omega, y, data.body_torque,
                           data.hinge_torque, data.ws, data.IA, data.tmp, data.out)
        return data.out


@dataclass(frozen=True, eq=False)
class SpatialData:
    """Per-call scratch of the three-dimensional right-hand side (not shared between
    threads): workspace ``ws``, articulated inertias ``IA``, scratch ``tmp``, output ``out``
    and the applied torques ``body_torque``, ``hinge_torque`` that :meth:`SpatialModel.rhs`
    reads (write into them in place; the buffers cannot be swapped). Made by
    :meth:`SpatialModel.create_data`."""

    ws: np.ndarray
    IA: np.ndarray
    tmp: np.ndarray
    out: np.ndarray
    body_torque: np.ndarray
    hinge_torque: np.ndarray
    model: SpatialModel = field(repr=False)
    _address: int = field(default=0, repr=False)
    _keep: tuple = field(default=(), repr=False)


def _inputs(model: SpatialModel, body_torque, hinge_torque, dtype):
    n, nh = model.n, model.layout.nv - 3
    bt = np.zeros((n, 3), dtype=dtype) if body_torque is None else np.asarray(
        body_torque, dtype=dtype)
    ht = np.zeros(nh, dtype=dtype) if hinge_torque is None else np.asarray(
        hinge_torque, dtype=dtype)
    if bt.shape not in ((n, 3), (n, 9)):
        raise ValueError(f"body_torque must have shape ({n}, 3) or, a wrench per body, "
                         f"({n}, 9), got {bt.shape}")
    if ht.shape != (nh,):
        raise ValueError(f"hinge_torque must have shape ({nh},), got {ht.shape}")
    return bt, ht


def rhs(model: SpatialModel, y: np.ndarray, body_torque: np.ndarray | None = None,
        hinge_torque: np.ndarray | None = None, data: SpatialData | None = None) -> np.ndarray:
    """dy/dt of the three-dimensional chain (O(N) articulated-body recursion).

    Parameters
    ----------
    model : SpatialModel
    y : (nq + nv,) array
        State in the layout of :mod:`chainsat.dynamics.coordinates`.
    body_torque : (n, 3) or (n, 9) array, optional
        External torque G_E^p on each body about its mass centre, body components, N m; or a
        wrench per body: that torque, a force (body components, N) and its point (body
        frame from the body's reference point, m) (:func:`wrench`).
    hinge_torque : (nv - 3,) array, optional
        Applied torque per hinge degree of freedom (conjugate to its speed), N m.
    data : SpatialData, optional
        Scratch to reuse.

    Returns
    -------
    (nq + nv,) array; a copy unless ``data`` is given (then ``data.out``).
    """
    y = np.asarray(y)
    complex_step = np.iscomplexobj(y)
    dtype = complex if complex_step else float
    if data is None or data.ws.dtype != np.dtype(dtype):
        data = model.create_data(dtype)
        fresh = True
    else:
        fresh = False
    bt, ht = _inputs(model, body_torque, hinge_torque, dtype)
    y = np.ascontiguousarray(y, dtype=dtype)
    kernel = ab.rhs.py_func if complex_step else ab.rhs
    kernel(model.ints, model.props, model.omega, y, bt, ht, data.ws, data.IA, data.tmp,
           data.out)
    return data.out.copy() if fresh else data.out


def evaluate(model: SpatialModel, y: np.ndarray, body_torque: np.ndarray | None = None,
             hinge_torque: np.ndarray | None = None) -> SpatialData:
    """Run :func:`rhs` and return the filled scratch (positions, velocities, accelerations,
    articulated quantities) for post-processing such as hinge loads."""
    data = model.create_data(float)
    rhs(model, y, body_torque, hinge_torque, data)
    return data


def base_acceleration(model: SpatialModel, data: SpatialData) -> np.ndarray:
    """Acceleration of the composite mass centre from an evaluated ``data`` (m/s^2).

    Zero up to round-off when the recursion is consistent (the mass centre stays on the
    orbit, module docstring of :mod:`chainsat.dynamics.articulated`).
    """
    ws = data.ws
    m = model.props[:, ab.P_M]
    a = ws[:, ab.W_A:ab.W_A + 6]
    G = ws[:, ab.W_G:ab.W_G + 3]
    # linear acceleration of each mass centre: a_O + alpha x G, plus the centripetal term of
    # the inertial velocity field, minus the frame's own (relative acceleration in F_t is
    # what the constrained model keeps at zero)
    lin = a[:, 3:] + np.cross(a[:, :3], G)
    w = ws[:, ab.W_V:ab.W_V + 3]
    u = ws[:, ab.W_V + 3:ab.W_V + 6] + np.cross(w, G)
    lin = lin + np.cross(w, u)
    return m @ lin / m.sum()


def positions(model: SpatialModel, y: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                            np.ndarray]:
    """Rotations C_k (n, 3, 3), reference points (n, 3) and mass centres (n, 3) in F_t, m,
    about the composite mass centre."""
    data = model.create_data(float)
    ab.kinematics(model.ints, model.props, model.omega, np.asarray(y, dtype=float), data.ws,
                  data.tmp)
    ws = data.ws
    return (ws[:, ab.W_C:ab.W_C + 9].reshape(-1, 3, 3).copy(),
            ws[:, ab.W_H:ab.W_H + 3].copy(), ws[:, ab.W_G:ab.W_G + 3].copy())


def jacobi_integral(model: SpatialModel, y: np.ndarray, mu: float = 0.0,
                    radius: float = 1.0) -> float:
    """Jacobi integral h = T2 - T0 + V + V_springs in the orbiting frame, J.

    T2: kinetic energy of the motion relative to F_t; T0: that of the frame's rotation
    alone; V: gravity-gradient potential (mass centres and each body's inertia, Eqs. 4, 8),
    or with ``mu > 0`` the exact point-mass potential of each body at its true position
    (MacCullagh), its constant and its part linear in the positions removed; V_springs: hinge
    springs (exact for revolute and universal hinges and for isotropic spherical springs).
    Conserved on a circular orbit without dampers or inputs.
    """
    data = model.create_data(float)
    y = np.asarray(y, dtype=float)
    ab.kinematics(model.ints, model.props, model.omega, y, data.ws, data.tmp)
    ws = data.ws
    m = model.props[:, ab.P_M]
    G = ws[:, ab.W_G:ab.W_G + 3]
    vG = ws[:, ab.W_VG:ab.W_VG + 3]
    w = ws[:, ab.W_W:ab.W_W + 3]
    Ic = ws[:, ab.W_IC:ab.W_IC + 9].reshape(-1, 3, 3)
    W2 = model.omega**2
    T2 = 0.5 * np.sum(m * np.sum(vG**2, axis=1)) + 0.5 * np.einsum("ka,kab,kb->", w, Ic, w)
    T0 = 0.5 * W2 * (np.sum(m * (G[:, 0] ** 2 + G[:, 1] ** 2)) + np.sum(Ic[:, 2, 2]))
    if mu == 0.0:
        V = (-0.5 * W2 * np.sum(m * (3.0 * G[:, 0] ** 2 - np.sum(G**2, axis=1)))
             + 0.5 * W2 * np.sum(3.0 * Ic[:, 0, 0] - np.trace(Ic, axis1=1, axis2=2)))
    else:
        # -mu m (1/|r| - 1/R) less its part linear in G, to round-off: with
        # q = (1 + delta)^(-1/2), q - 1 + delta/2 = (q - 1)^2 (2 q + 1) / (2 q^2), so the
        # bracket below is that minus |g|^2 / 2 and nothing of order g cancels
        g = G / radius
        delta = 2.0 * g[:, 0] + np.sum(g**2, axis=1)
        qm1 = np.expm1(-0.5 * np.log1p(delta))
        q = 1.0 + qm1
        second = qm1**2 * (2.0 * q + 1.0) / (2.0 * q**2) - 0.5 * np.sum(g**2, axis=1)
        V = np.sum(-mu * m / radius * second)
        r = g + np.array([1.0, 0.0, 0.0])
        u = r / np.linalg.norm(r, axis=1)[:, None]
        uIu = np.einsum("ka,kab,kb->k", u, Ic, u)
        V += np.sum(-mu / (2.0 * radius**3) * (1.0 + delta) ** -1.5
                    * (np.trace(Ic, axis1=1, axis2=2) - 3.0 * uIu))
    theta = model.layout.hinge_coordinates(y)
    k = np.concatenate([model.props[j, ab.P_K:ab.P_K + model.layout.v_count[j]]
                        for j in range(1, model.n)]) if model.n > 1 else np.zeros(0)
    return float(T2 - T0 + V + 0.5 * np.sum(k * theta**2))


def hinge_loads(model: SpatialModel, y: np.ndarray, body_torque: np.ndarray | None = None,
                hinge_torque: np.ndarray | None = None, frame: tuple | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """Force and torque that B_(n-1) exerts on B_n at each hinge O_n (n = 1..N).

    From the articulated-body recursion: the spatial force transmitted across hinge n is
    what accelerates the whole outboard sub-chain, ``IA_n a_n + pA_n``. Its moment is taken
    about the hinge point O_n. Both in B_n components (N, N m), shape (N, 3). For a revolute
    hinge the torque's component along the axis is the applied torque plus springs and
    dampers; the rest is the constraint torque about the locked axes. ``frame`` = (rate,
    accel, tidal, mu, radius): the orbital frame and field at this instant (an eccentric orbit
    or the inverse-square field, :func:`chainsat.dynamics.articulated.rhs_field`); None: the
    circular orbit's gravity gradient.
    """
    if frame is None:
        data = evaluate(model, y, body_torque, hinge_torque)
    else:
        data = model.create_data(float)
        bt, ht = _inputs(model, body_torque, hinge_torque, float)
        rate, accel, tidal, mu, radius = frame
        ab.rhs_field(model.ints, model.props, rate, accel, tidal, mu, radius,
                     np.ascontiguousarray(y, dtype=float), bt, ht, data.ws, data.IA, data.tmp,
                     data.out)
    ws, IA = data.ws, data.IA
    n = model.n
    force = np.zeros((n - 1, 3))
    torque = np.zeros((n - 1, 3))
    # The inward pass left IA_k, and pA_k before the parent's accumulation, in place for
    # children: the transmitted force of body k is IA_k a_k + pA_k for k >= 1.
    for k in range(1, n):
        f = IA[k].reshape(6, 6) @ ws[k, ab.W_A:ab.W_A + 6] + ws[k, ab.W_PA:ab.W_PA + 6]
        H = ws[k, ab.W_H:ab.W_H + 3]
        C = ws[k, ab.W_C:ab.W_C + 9].reshape(3, 3)
        force[k - 1] = C.T @ f[3:]
        torque[k - 1] = C.T @ (f[:3] - np.cross(H, f[3:]))
    return force, torque
