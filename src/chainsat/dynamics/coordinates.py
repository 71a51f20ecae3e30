"""The state layout of the three-dimensional chain: generalized coordinates and speeds.

One layout for every model (the planar chain is the case of revolute hinges about t3):

``y = [q0 (4), hinge positions..., w0 (3), hinge speeds...]``

- ``q0``: B0's unit quaternion (w, x, y, z), body -> F_t (see :mod:`chainsat.rotations`);
- ``w0``: B0's angular velocity relative to F_t, B0 components, rad/s;
- per hinge O_n, by kind (position coordinates / speeds):

  ============  ==========================================  ===================================
  kind          position                                    speed
  ============  ==========================================  ===================================
  revolute      angle q about ``a`` (rad)                   dq/dt (rad/s)
  universal     q1 about ``a`` (in B_(n-1)), q2 about       dq1/dt, dq2/dt (rad/s)
                ``b`` (in B_n): R_n = rot(a, q1) rot(b, q2)
  spherical     quaternion of R_n (4)                       B_n's angular velocity relative to
                                                            B_(n-1), B_n components (rad/s)
  fixed         none                                        none
  ============  ==========================================  ===================================

with R_n the rotation taking B_n components to B_(n-1) components, so that body n's attitude
is ``C_n = C_(n-1) R_n`` and ``C_0 = R(q0)``. Generalized forces are conjugate to the speeds:
a torque on B0 in its own components, a torque per revolute or universal angle, and a torque
vector in B_n components for a spherical hinge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import rotations as rt
from ..errors import ModelError
from ..model import Spacecraft, SpatialInitialState

KIND_CODE = {"base": 0, "revolute": 1, "universal": 2, "spherical": 3, "fixed": 4}


@dataclass(frozen=True)
class StateLayout:
    """Where each body's coordinates sit in the state vector ``y`` (see module docstring).

    Attributes
    ----------
    kinds : tuple of str
        Per body: ``"base"`` for B0, then each inboard hinge's kind.
    axes : (n, 2, 3) array
        Hinge axes (unused rows zero).
    q_start, q_count, v_start, v_count : (n,) int arrays
        Start index in ``y`` and number of position coordinates / speeds of each body's joint.
    nq, nv : int
        Numbers of position coordinates and speeds; ``len(y) == nq + nv``.
    body_names : tuple of str
    parent : tuple of int
        Each body's inboard body (-1 for B0).
    wheel_parent : tuple of int
        The body carrying each reaction wheel; the wheels' speeds relative to their bodies
        (rad/s) close the state, after the bodies' speeds: ``len(y) == nq + nv + nw``.
    wheel_names : tuple of str
    """

    kinds: tuple[str, ...]
    axes: np.ndarray
    q_start: np.ndarray
    q_count: np.ndarray
    v_start: np.ndarray
    v_count: np.ndarray
    nq: int
    nv: int
    body_names: tuple[str, ...]
    parent: tuple[int, ...] = ()
    wheel_parent: tuple[int, ...] = ()
    wheel_names: tuple[str, ...] = ()

    @classmethod
    def from_spacecraft(cls, sc: Spacecraft) -> StateLayout:
        """The layout of ``sc``'s bodies and hinges."""
        kinds = ("base", *(h.kind for h in sc.hinges))
        n = len(kinds)
        axes = np.zeros((n, 2, 3))
        qc = np.array([4] + [h.nq for h in sc.hinges], dtype=np.int64)
        vc = np.array([3] + [h.ndof for h in sc.hinges], dtype=np.int64)
        for k, h in enumerate(sc.hinges, start=1):
            for j, a in enumerate(h.axes):
                axes[k, j] = a
        nq = int(qc.sum())
        qs = np.concatenate([[0], np.cumsum(qc)[:-1]]).astype(np.int64)
        vs = (nq + np.concatenate([[0], np.cumsum(vc)[:-1]])).astype(np.int64)
        for arr in (axes, qs, qc, vs, vc):
            arr.flags.writeable = False
        index = {name: k for k, name in enumerate(sc.body_names)}
        return cls(kinds, axes, qs, qc, vs, vc, nq, int(vc.sum()), tuple(sc.body_names),
                   tuple(sc.parents), tuple(index[w.body] for w in sc.wheels),
                   tuple(w.name for w in sc.wheels))

    def __post_init__(self) -> None:
        if not self.parent:
            object.__setattr__(self, "parent", tuple(range(-1, len(self.kinds) - 1)))

    def hinge_name(self, k: int) -> str:
        """``inboard-outboard`` name of body k's inboard hinge."""
        return f"{self.body_names[self.parent[k]]}-{self.body_names[k]}"

    @property
    def n(self) -> int:
        """Number of bodies."""
        return len(self.kinds)

    @property
    def nw(self) -> int:
        """Number of reaction wheels."""
        return len(self.wheel_parent)

    @property
    def wheel_start(self) -> int:
        """Index in ``y`` of the first wheel speed."""
        return self.nq + self.nv

    @property
    def size(self) -> int:
        """Length of the state vector."""
        return self.nq + self.nv + self.nw

    def position_names(self) -> list[str]:
        """Names of the position coordinates, in order."""
        out = [f"q[{self.body_names[0]}].{c}" for c in "wxyz"]
        for k in range(1, self.n):
            hinge = self.hinge_name(k)
            if self.kinds[k] == "spherical":
                out += [f"q[{hinge}].{c}" for c in "wxyz"]
            else:
                out += [f"q[{hinge}].q{j + 1}" for j in range(self.q_count[k])]
        return out

    def speed_names(self) -> list[str]:
        """Names of the speeds (and of the generalized forces conjugate to them)."""
        out = [f"w[{self.body_names[0]}].{c}" for c in "xyz"]
        for k in range(1, self.n):
            hinge = self.hinge_name(k)
            if self.kinds[k] == "spherical":
                out += [f"w[{hinge}].{c}" for c in "xyz"]
            else:
                out += [f"dq[{hinge}].q{j + 1}" for j in range(self.v_count[k])]
        return out

    def wheel_speed_names(self) -> list[str]:
        """Names of the wheel speeds (relative to their bodies), after the speeds."""
        return [f"W[{name}]" for name in self.wheel_names]

    def minimal_names(self) -> list[str]:
        """Names of the minimal position coordinates (rotation vectors for quaternions)."""
        out = [f"rot[{self.body_names[0]}].{c}" for c in "xyz"]
        for k in range(1, self.n):
            hinge = self.hinge_name(k)
            if self.kinds[k] == "spherical":
                out += [f"rot[{hinge}].{c}" for c in "xyz"]
            else:
                out += [f"q[{hinge}].q{j + 1}" for j in range(self.v_count[k])]
        return out

    def speed_body(self) -> np.ndarray:
        """For each speed, the index of the body whose joint it belongs to."""
        return np.repeat(np.arange(self.n), self.v_count)

    # --- conversions -----------------------------------------------------------------------

    def relative_rotation(self, k: int, qk: np.ndarray) -> np.ndarray:
        """R_k (B_k -> B_(k-1) components) from hinge k's position coordinates."""
        kind = self.kinds[k]
        if kind == "revolute":
            return rt.rot(self.axes[k, 0], qk[0])
        if kind == "universal":
            return rt.rot(self.axes[k, 0], qk[0]) @ rt.rot(self.axes[k, 1], qk[1])
        if kind == "spherical":
            return rt.quat_to_matrix(qk)
        return np.eye(3, dtype=np.result_type(qk, float))

    def rotations(self, y: np.ndarray) -> np.ndarray:
        """C_k, body k -> F_t, for every body: (n, 3, 3)."""
        C = np.empty((self.n, 3, 3), dtype=np.result_type(y, float))
        C[0] = rt.quat_to_matrix(y[0:4])
        for k in range(1, self.n):
            s = self.q_start[k]
            C[k] = C[self.parent[k]] @ self.relative_rotation(k, y[s:s + self.q_count[k]])
        return C

    def quaternions(self, y: np.ndarray) -> np.ndarray:
        """Each body's quaternion (body -> F_t), (n, 4), sign chosen continuous along B0's."""
        q = np.empty((self.n, 4))
        q[0] = y[0:4] / np.linalg.norm(y[0:4])
        for k in range(1, self.n):
            s = self.q_start[k]
            qk = y[s:s + self.q_count[k]]
            kind = self.kinds[k]
            if kind == "revolute":
                rel = rt.axis_angle_quat(self.axes[k, 0], qk[0])
            elif kind == "universal":
                rel = rt.quat_mul(rt.axis_angle_quat(self.axes[k, 0], qk[0]),
                                  rt.axis_angle_quat(self.axes[k, 1], qk[1]))
            elif kind == "spherical":
                rel = qk / np.linalg.norm(qk)
            else:
                rel = np.array([1.0, 0.0, 0.0, 0.0])
            q[k] = rt.quat_mul(q[self.parent[k]], rel)
        return q

    def angular_velocities(self, y: np.ndarray) -> np.ndarray:
        """Each body's angular velocity relative to F_t, body components, (n, 3), rad/s."""
        C = self.rotations(y)
        w_t = np.empty((self.n, 3))
        w_t[0] = C[0] @ y[self.v_start[0]:self.v_start[0] + 3]
        for k in range(1, self.n):
            w_t[k] = w_t[self.parent[k]] + self._joint_rate(k, y, C)
        return np.einsum("kba,kb->ka", C, w_t)

    def _joint_rate(self, k: int, y: np.ndarray, C: np.ndarray) -> np.ndarray:
        """Hinge k's relative angular velocity, F_t components."""
        v = y[self.v_start[k]:self.v_start[k] + self.v_count[k]]
        kind = self.kinds[k]
        if kind == "revolute":
            return C[self.parent[k]] @ self.axes[k, 0] * v[0]
        if kind == "universal":
            return C[self.parent[k]] @ self.axes[k, 0] * v[0] + C[k] @ self.axes[k, 1] * v[1]
        if kind == "spherical":
            return C[k] @ v
        return np.zeros(3)

    def hinge_coordinates(self, y: np.ndarray) -> np.ndarray:
        """Hinge angles per degree of freedom (rad), (nv - 3,): revolute and universal angles,
        and for a spherical hinge the rotation vector of R_n (B_n components)."""
        out = []
        for k in range(1, self.n):
            s = self.q_start[k]
            qk = y[s:s + self.q_count[k]]
            out.extend(rt.rotvec_from_quat(qk) if self.kinds[k] == "spherical" else qk)
        return np.array(out, dtype=float)

    def from_body_states(self, quaternion: np.ndarray, omega: np.ndarray,
                         field: str = "initial") -> np.ndarray:
        """The state ``y`` of given body attitudes and rates (checked against the hinges).

        Parameters
        ----------
        quaternion : (n, 4) array
            Body -> F_t unit quaternions.
        omega : (n, 3) array
            Angular velocities relative to F_t, body components, rad/s.
        field : str
            Name used in error messages.
        """
        quaternion = np.asarray(quaternion, dtype=float)
        omega = np.asarray(omega, dtype=float)
        C = np.array([rt.quat_to_matrix(q) for q in quaternion])
        y = np.zeros(self.size)
        y[0:4] = quaternion[0] / np.linalg.norm(quaternion[0])
        y[self.v_start[0]:self.v_start[0] + 3] = omega[0]
        for k in range(1, self.n):
            p = self.parent[k]
            R = C[p].T @ C[k]  # B_k -> inboard body
            w_rel = R @ omega[k] - omega[p]  # relative rate, inboard body's components
            qs, vs, kind = self.q_start[k], self.v_start[k], self.kinds[k]
            hinge = self.hinge_name(k)
            if kind == "spherical":
                y[qs:qs + 4] = rt.matrix_to_quat(R)
                y[vs:vs + 3] = R.T @ w_rel
            elif kind == "fixed":
                pass
            else:
                a = self.axes[k, 0]
                if kind == "revolute":
                    rv = rt.rotvec_from_quat(rt.matrix_to_quat(R))
                    angle = float(rv @ a)
                    y[qs] = angle
                    y[vs] = float(w_rel @ a)
                else:  # universal: R = rot(a, q1) rot(b, q2)
                    b = self.axes[k, 1]
                    angles = _universal_angles(R, a, b)
                    y[qs:qs + 2] = angles
                    sa = a
                    sb = rt.rot(a, angles[0]) @ b
                    A = np.stack([sa, sb], axis=1)
                    y[vs:vs + 2] = np.linalg.lstsq(A, w_rel, rcond=None)[0]
            # consistency: the hinge must reproduce both the attitude and the rate
            qk = y[qs:qs + self.q_count[k]]
            R_back = self.relative_rotation(k, qk)
            yy = y.copy()
            if np.max(np.abs(R_back - R)) > 1e-6:
                raise ModelError(f"{field}.quaternion[{k}]", list(quaternion[k]),
                                 f"not reachable through the {kind} hinge {hinge} from body "
                                 f"{self.body_names[p]}'s attitude")
            Cb = C.copy()
            Cb[k] = C[p] @ R_back
            w_back = self._joint_rate(k, yy, Cb)
            if np.max(np.abs(w_back - C[p] @ w_rel)) > 1e-6 * max(1.0, np.abs(w_rel).max()):
                raise ModelError(f"{field}.omega[{k}]", list(omega[k]),
                                 f"relative rate not allowed by the {kind} hinge {hinge}")
        return y

    def from_planar(self, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
        """The state of a planar configuration: relative angles phi_p (rad) and rates
        dphi_p/dt (rad/s) about t3 (the paper's variables)."""
        phi = np.asarray(phi, dtype=float)
        dphi = np.asarray(dphi, dtype=float)
        theta = np.cumsum(phi)
        dtheta = np.cumsum(dphi)
        q = np.array([rt.axis_angle_quat(rt.E3, th) for th in theta])
        w = np.zeros((self.n, 3))
        w[:, 2] = dtheta
        return self.from_body_states(q, w, field="initial.phi")

    def from_initial(self, initial: object) -> np.ndarray:
        """The state of a model file's initial condition (planar or spatial)."""
        if isinstance(initial, SpatialInitialState):
            return self.from_body_states(np.array(initial.quaternion), np.array(initial.omega))
        raise TypeError("use from_planar for a planar InitialState")

    def normalize(self, y: np.ndarray) -> np.ndarray:
        """``y`` with every quaternion scaled to unit norm."""
        y = np.array(y, dtype=float)
        y[0:4] /= np.linalg.norm(y[0:4])
        for k in range(1, self.n):
            if self.kinds[k] == "spherical":
                s = self.q_start[k]
                y[s:s + 4] /= np.linalg.norm(y[s:s + 4])
        return y


def _universal_angles(R: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """q1, q2 with rot(a, q1) rot(b, q2) = R (least squares if R is not reachable)."""
    from scipy.optimize import least_squares

    def res(x):
        return (rt.rot(a, x[0]) @ rt.rot(b, x[1]) - R).ravel()

    best = None
    for g1 in (0.0, np.pi / 2, -np.pi / 2, np.pi):
        for g2 in (0.0, np.pi / 2, -np.pi / 2):
            sol = least_squares(res, [g1, g2], xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if best is None or sol.cost < best.cost:
                best = sol
    angles = (best.x + np.pi) % (2 * np.pi) - np.pi
    return angles


def initial_state(sc: Spacecraft, layout: StateLayout, y0: np.ndarray | None = None
                  ) -> np.ndarray:
    """The initial state in ``layout``: ``y0`` if given (checked, quaternions normalized),
    else the spacecraft's [initial] (three-dimensional or planar), else rest at the vertical
    attitude; the wheels at their initial speeds."""
    from ..model import InitialState

    if y0 is not None:
        y = np.asarray(y0, dtype=float)
        if y.shape != (layout.size,) or not np.all(np.isfinite(y)):
            raise ModelError("y0", f"shape {y.shape}", f"must be {layout.size} finite numbers "
                             "in the state layout of chainsat.dynamics.coordinates")
        return layout.normalize(y)
    if isinstance(sc.initial, SpatialInitialState):
        y = layout.from_initial(sc.initial)
    elif isinstance(sc.initial, InitialState):
        phi, rate = sc.initial.relative()
        y = layout.from_planar(phi, rate * sc.orbit.rate)
    else:
        y = layout.from_planar(np.zeros(layout.n), np.zeros(layout.n))
    y[layout.wheel_start:] = [w.speed for w in sc.wheels]  # each wheel's initial speed
    return y
