"""Flight software at a sample rate on the exact three-dimensional model.

Each controller of the spacecraft (:class:`chainsat.model.Controller`) runs once per sample
period on the sampled state and writes its actuators' commands, which are held constant until
the next sample (zero-order hold, as flight software runs). Between samples the compiled DOP853
loop (:mod:`chainsat.fast.integrator`) integrates the exact model with those commands: it is
restarted at every sample (the right-hand side jumps there) with the step size it had reached,
so a sample costs one fresh derivative and the step control carries on. The built-in laws are
compiled functions (no Python per integrator stage; one call per sample).

``attitude_pd``: Wie's quaternion feedback (Space Vehicle Dynamics and Control, 2nd ed.,
sec. 7.3), ``u = -Kp sgn(dq_w) dq_v - Kd w`` on B0, with ``dq = q_t^* q`` the error of B0's
quaternion q (body -> F_t) from the target q_t and w B0's rate relative to F_t (body
components). A wheel's motor torque tau acts on the wheel about its axis a and on the body as
``-tau a``; the wheel torques are the least-squares allocation ``tau = -pinv(A) u`` (A: the
axes as columns), each clipped to its wheel's largest torque. For small errors
``dq_v = theta / 2``, so with ``Kp = 2 w_n^2 J`` and ``Kd = 2 zeta w_n J`` each axis of a rigid
body is the second-order loop of natural frequency w_n and damping ratio zeta.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit

from ..dynamics.spatial_model import SpatialModel
from ..model import Spacecraft

__all__ = ["PDLaw", "PythonLaw", "attitude_pd_command", "pd_laws", "run_closed_loop",
           "wheel_torque_applied"]


@njit(cache=True, nogil=True)
def attitude_pd_command(y, nq, qt, kp, kd, alloc, joint, tmax, ht):
    """One sample of the quaternion-feedback PD law (module docstring): writes the clipped
    motor torques of the wheels it commands into ``ht[joint[j]]``.

    Parameters
    ----------
    y : state (layout of :mod:`chainsat.dynamics.coordinates`; trailing entries ignored).
    nq : index of B0's first speed.
    qt : (4,) target quaternion (w, x, y, z), body -> F_t.
    kp, kd : (3,) diagonal gains, N m and N m s/rad.
    alloc : (m, 3) allocation, wheel torques per unit body torque (``-pinv(A)``).
    joint : (m,) int, each wheel's entry in the joint-input vector ``ht``.
    tmax : (m,) largest motor torques, N m.
    ht : joint inputs, written in place.
    """
    qw, qx, qy, qz = y[0], y[1], y[2], y[3]
    r = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw * r, qx * r, qy * r, qz * r
    tw, tx, ty, tz = qt[0], -qt[1], -qt[2], -qt[3]  # q_t^*
    ew = tw * qw - tx * qx - ty * qy - tz * qz
    ex = tw * qx + tx * qw + ty * qz - tz * qy
    ey = tw * qy - tx * qz + ty * qw + tz * qx
    ez = tw * qz + tx * qy - ty * qx + tz * qw
    sgn = 1.0 if ew >= 0.0 else -1.0
    u0 = -kp[0] * sgn * ex - kd[0] * y[nq]
    u1 = -kp[1] * sgn * ey - kd[1] * y[nq + 1]
    u2 = -kp[2] * sgn * ez - kd[2] * y[nq + 2]
    for j in range(joint.shape[0]):
        tau = alloc[j, 0] * u0 + alloc[j, 1] * u1 + alloc[j, 2] * u2
        ht[joint[j]] = min(tmax[j], max(-tmax[j], tau))


class PDLaw:
    """The packed constants of one ``attitude_pd`` controller (arrays for
    :func:`attitude_pd_command`)."""

    def __init__(self, model: SpatialModel, sc: Spacecraft, index: int) -> None:
        ctl = sc.controllers[index]
        wheels = sc.controlled_wheels(ctl)
        lay = model.layout
        axes = np.array([sc.wheels[j].axis for j in wheels]).T  # (3, m)
        self.sample = float(ctl.sample)
        self.nq = int(lay.nq)
        self.qt = np.array(ctl.target_quaternion)
        self.kp = np.array(ctl.kp)
        self.kd = np.array(ctl.kd)
        self.alloc = np.ascontiguousarray(-np.linalg.pinv(axes))
        self.joint = np.array([lay.nv - 3 + j for j in wheels], dtype=np.int64)
        self.tmax = np.array([min(sc.wheels[j].max_torque, 1e300) for j in wheels])
        self.wheels = wheels

    def __call__(self, t: float, y: np.ndarray, ht: np.ndarray) -> None:
        attitude_pd_command(y, self.nq, self.qt, self.kp, self.kd, self.alloc, self.joint,
                            self.tmax, ht)


class PythonLaw:
    """A ``python`` controller: ``function(t, sensed) -> commands`` once per sample
    (:class:`chainsat.model.Controller`), its commands checked and clipped."""

    def __init__(self, model: SpatialModel, sc: Spacecraft, index: int) -> None:
        ctl = sc.controllers[index]
        self.function = _resolve(ctl.function, f"controller[{index}].function")
        self.name = f"controller[{index}].function"
        self.sample = float(ctl.sample)
        self.wheels = sc.controlled_wheels(ctl)
        lay = model.layout
        self.nq = int(lay.nq)
        self.speed_at = np.array([lay.wheel_start + j for j in self.wheels])
        self.joint = np.array([lay.nv - 3 + j for j in self.wheels], dtype=np.int64)
        self.tmax = np.array([sc.wheels[j].max_torque for j in self.wheels])

    def __call__(self, t: float, y: np.ndarray, ht: np.ndarray) -> None:
        from ..errors import ModelError

        sensed = {"t": t, "quaternion": y[0:4] / np.linalg.norm(y[0:4]),
                  "omega": y[self.nq:self.nq + 3].copy(), "wheel_speed": y[self.speed_at],
                  "state": y.copy()}
        out = np.asarray(self.function(t, sensed), dtype=float).ravel()
        if out.shape != (len(self.wheels),) or not np.all(np.isfinite(out)):
            raise ModelError(f"{self.name}(t, sensed)", f"{out[:6]} at t = {t:.9g} s",
                             f"must return {len(self.wheels)} finite motor torques, N m")
        ht[self.joint] = np.clip(out, -self.tmax, self.tmax)


def _resolve(function, name: str):
    """A callable, or ``module:function`` imported."""
    if callable(function):
        return function
    import importlib

    from ..errors import ModelError

    module, attr = function.split(":")
    try:
        found = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as err:
        raise ModelError(name, function, f"cannot be imported ({err})") from None
    if not callable(found):
        raise ModelError(name, function, "is not callable")
    return found


def pd_laws(model: SpatialModel, sc: Spacecraft) -> list:
    """The spacecraft's controllers, packed: :class:`PDLaw` or :class:`PythonLaw`."""
    return [PDLaw(model, sc, k) if c.kind == "attitude_pd" else PythonLaw(model, sc, k)
            for k, c in enumerate(sc.controllers)]


def _pd_samples(args, ht, t_eval, sample, nseg, y, f, K, work, fstate, istate, buf, seg,
                out_y, out_u, rows, rtol, atol, A, B, D, E3, E5, max_steps, qt, kp, kd, alloc,
                joint, tmax, nq):
    """The sample loop of :func:`run_closed_loop` for one ``attitude_pd`` law, compiled with
    the integrator's loop for one rhs (template bound by :func:`_compiled_samples`).
    Returns (status, rows filled, segments done)."""
    nt = t_eval.shape[0]
    t_end = t_eval[nt - 1]
    status = 0
    for k in range(nseg):
        t0 = k * sample
        t1 = t_end if k == nseg - 1 else (k + 1) * sample
        hi = rows
        while hi < nt and t_eval[hi] <= t1:
            hi += 1
        m = hi - rows
        seg[0] = t0
        for i in range(m):
            seg[1 + i] = t_eval[rows + i]
        count = m + 1
        if m == 0 or seg[m] < t1:
            seg[count] = t1
            count += 1
        if istate[0] != 0:
            fstate[0] = t0
            istate[1] = 1
            _rhs(args, y, f)  # noqa: F821 (bound by _compiled_samples)
        status = _loop(args, seg[:count], rtol, atol, A, B, D, E3, E5, K, buf, y, f,  # noqa: F821
                       work, fstate, istate, max_steps, 1 << 60)
        if status != 0:
            return status, rows, k
        for i in range(m):
            for j in range(y.shape[0]):
                out_y[rows + i, j] = buf[1 + i, j]
            for j in range(ht.shape[0]):
                out_u[rows + i, j] = ht[j]
        rows = hi
        attitude_pd_command(y, nq, qt, kp, kd, alloc, joint, tmax, ht)
    return status, rows, nseg


_SAMPLE_LOOPS: dict = {}


def _compiled_samples(rhs):
    """:func:`_pd_samples` compiled for ``rhs`` (its integrator loop inlined, cached on disk
    under a name carrying the stamps of the rhs's file and of the integrator's)."""
    loop = _SAMPLE_LOOPS.get(rhs)
    if loop is None:
        import hashlib
        import os

        from ..fast import integrator as fi

        st = os.stat(fi.__file__)
        stamp = hashlib.blake2s(f"{st.st_mtime_ns}:{st.st_size}".encode(),
                                digest_size=4).hexdigest()
        func = rhs.py_func
        tag = (f"{func.__module__}.{func.__qualname__}".replace(".", "_") + "_"
               + fi._stamp(rhs) + stamp)
        namespace = dict(globals())
        namespace["_rhs"] = rhs
        namespace["_loop"] = fi.compiled_loop(rhs)
        loop = fi._bind(_pd_samples, tag, namespace)
        _SAMPLE_LOOPS[rhs] = loop
    return loop


def run_closed_loop(rhs: Callable, args: tuple, ht: np.ndarray, laws: list,
                    y0: np.ndarray, t_eval: np.ndarray, rtol: float, atol: np.ndarray,
                    max_steps: int = 10_000_000):
    """Integrate with the controllers in the loop (module docstring).

    Parameters
    ----------
    rhs, args : the compiled right-hand side and its data (:mod:`chainsat.fast.integrator`);
        ``ht`` is the joint-input array inside ``args`` that the laws write.
    laws : controllers, each ``law(t, y, ht)`` with a ``sample`` period (s); all run at the
        first one's sample period (the spacecraft's controllers must share it).
    y0 : state at t = 0; ``t_eval``: increasing output times from 0, s.

    Returns
    -------
    (y (rows, n), commands (rows, len(ht)), status, message, t_reached, y_last, nfev)
        ``commands`` are the inputs held over the interval ending at each output time (at
        t = 0: the first command).
    """
    from ..fast import integrator as fi

    loop = fi.compiled_loop(rhs)
    y = np.array(y0, dtype=np.float64)
    n = y.shape[0]
    t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
    atol = np.ascontiguousarray(atol, dtype=np.float64)
    nt = t_eval.shape[0]
    out_y = np.zeros((nt, n))
    out_u = np.zeros((nt, ht.shape[0]))
    seg = np.zeros(nt + 2)
    buf = np.zeros((nt + 2, n))
    K = np.zeros((16, n))
    f = np.zeros(n)
    work = np.zeros((3, n))
    fstate = np.zeros(2)
    istate = np.zeros(4, dtype=np.int64)
    sample = laws[0].sample
    t_end = float(t_eval[-1])
    for law in laws:
        law(0.0, y, ht)
    rows = 0
    while rows < nt and t_eval[rows] <= 0.0:  # outputs at the start: the initial state
        out_y[rows] = y
        out_u[rows] = ht
        rows += 1
    status, message, t = fi.OK, "", 0.0
    nseg = max(1, math.ceil(t_end / sample - 1e-12))
    first = 0
    if len(laws) == 1 and isinstance(laws[0], PDLaw):  # the whole sample loop compiled
        law = laws[0]
        status, rows, first = _compiled_samples(rhs)(
            args, ht, t_eval, sample, nseg, y, f, K, work, fstate, istate, buf, seg, out_y,
            out_u, rows, float(rtol), atol, fi.TAB_A, fi.TAB_B, fi.TAB_D, fi.TAB_E3, fi.TAB_E5,
            int(max_steps), law.qt, law.kp, law.kd, law.alloc, law.joint, law.tmax, law.nq)
        if status != fi.OK:  # the failed segment again in Python, for its partial rows
            t = float(fstate[fi._T])
            message = fi.MESSAGES.get(int(status), f"status {status}")
            done = max(0, int(istate[fi._ROWS]) - 1)
            hi = int(np.searchsorted(t_eval, t_end if first == nseg - 1
                                     else (first + 1) * sample, side="right"))
            keep = min(hi - rows, done)
            out_y[rows:rows + keep] = buf[1:1 + keep]
            out_u[rows:rows + keep] = ht
            rows += keep
            return (out_y[:rows], out_u[:rows], int(status), message, t, y.copy(),
                    int(istate[fi._NFEV]))
        first = nseg
        t = t_end
    for k in range(first, nseg):
        t0 = k * sample
        t1 = t_end if k == nseg - 1 else (k + 1) * sample
        hi = int(np.searchsorted(t_eval, t1, side="right"))
        m = hi - rows
        seg[0] = t0
        seg[1:m + 1] = t_eval[rows:hi]
        count = m + 1
        if m == 0 or seg[m] < t1:
            seg[count] = t1
            count += 1
        if istate[fi._STARTED]:
            fstate[fi._T] = t0
            istate[fi._ROWS] = 1
            rhs(args, y, f)  # the inputs jumped: a fresh derivative
        status = loop(args, seg[:count], float(rtol), atol, fi.TAB_A, fi.TAB_B, fi.TAB_D,
                      fi.TAB_E3, fi.TAB_E5, K, buf, y, f, work, fstate, istate,
                      int(max_steps), 1 << 60)
        if status != fi.OK:
            t = float(fstate[fi._T])
            message = fi.MESSAGES.get(int(status), f"status {status}")
            done = max(0, int(istate[fi._ROWS]) - 1)
            keep = min(m, done)
            out_y[rows:rows + keep] = buf[1:1 + keep]
            out_u[rows:rows + keep] = ht
            rows += keep
            break
        out_y[rows:hi] = buf[1:m + 1]
        out_u[rows:hi] = ht
        rows = hi
        t = t1
        for law in laws:
            law(t1, y, ht)
    if status == fi.OK:
        message = fi.MESSAGES[fi.OK]
    return (out_y[:rows], out_u[:rows], int(status), message, t, y.copy(),
            int(istate[fi._NFEV]))


def wheel_torque_applied(model: SpatialModel, y: np.ndarray, commands: np.ndarray
                         ) -> np.ndarray:
    """The motor torque each wheel receives (N m, (rows, nw)): the command clipped to the
    wheel's largest torque and faded out within 0.1 % of its largest speed in the torque's
    direction (as the kernel applies it, :mod:`chainsat.dynamics.articulated`)."""
    from ..dynamics import articulated as ab

    lay = model.layout
    rows = model.props[model.n:]
    tau = np.asarray(commands)[:, lay.nv - 3:lay.nv - 3 + lay.nw]
    tau = np.clip(tau, -rows[:, ab.P_TMAX], rows[:, ab.P_TMAX])
    w = np.asarray(y)[:, lay.wheel_start:lay.wheel_start + lay.nw]
    margin = (rows[:, ab.P_WMAX] - np.where(tau >= 0.0, w, -w)) / rows[:, ab.P_WBAND]
    return tau * np.clip(margin, 0.0, 1.0)
