"""The exact three-dimensional dynamics in CasADi: the articulated-body kernel run on symbols.

:mod:`chainsat.dynamics.articulated` is written as plain arithmetic on scalars plus
``np.cos/np.sin/np.sqrt/np.arctan``, so its source is the one definition of the dynamics: numba
compiles it for floats, ``.py_func`` runs it on complex numbers (complex-step linearization),
and here the same function objects' code runs on CasADi ``SX`` scalars held in object arrays.
Each kernel function is rebuilt from its compiled dispatcher's Python code with a globals
dictionary in which the other kernel functions are their rebuilt twins and ``np`` is CasADi's
math; the expression graph CasADi records is then the recursion itself, with no hand-written
second copy. The kernel's one branch on state values (a spherical spring's rotation vector,
:func:`chainsat.dynamics.articulated._rotvec_factor`) is replaced by a branch-free
``if_else`` twin.

:func:`spatial_dynamics` wraps the result as :class:`~chainsat.dynamics.casadi_planar.NLPDynamics`
for the maneuver transcription: quaternion coordinates for B0 and ball joints, the speeds of
:mod:`chainsat.dynamics.coordinates`, inputs u = [body torques (3 per body, body components),
hinge torques per degree of freedom] as in the three-dimensional linear model.
"""

from __future__ import annotations

import functools
import types

import numpy as np

from ..errors import OptionalModule
from . import articulated as ab
from .casadi_planar import NLPDynamics
from .spatial_model import SpatialModel

ca = OptionalModule("casadi", "control", "optimal maneuvers (chainsat maneuver)")


class _CasadiMath:
    """The ``np`` functions the kernel calls, on CasADi scalars."""

    pi = np.pi

    @staticmethod
    def cos(x):
        return ca.cos(x)

    @staticmethod
    def sin(x):
        return ca.sin(x)

    @staticmethod
    def sqrt(x):
        return ca.sqrt(x)

    @staticmethod
    def arctan(x):
        return ca.atan(x)

    @staticmethod
    def expm1(x):
        return ca.expm1(x)

    @staticmethod
    def log1p(x):
        return ca.log1p(x)


def _rotvec_factor_sx(qw, qx, qy, qz):
    """Branch-free :func:`~chainsat.dynamics.articulated._rotvec_factor`: the same three
    cases selected by ``if_else``. Every case is evaluated, so each gets harmless arguments
    where it is not selected (a 0/0 there would be NaN in the derivatives, which multiply
    the selector's zero)."""
    nrm = ca.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    nrm = ca.if_else(qw < 0, -nrm, nrm)
    qw, qx, qy, qz = qw / nrm, qx / nrm, qy / nrm, qz / nrm
    s2 = qx * qx + qy * qy + qz * qz
    is_small = s2 < 1e-16
    sv = ca.sqrt(ca.if_else(is_small, 1.0, s2))
    is_near = qw >= sv
    w_small = ca.if_else(is_small, qw, 1.0)
    small = 2.0 / w_small * (1.0 - s2 / (3.0 * w_small * w_small))
    w_near = ca.if_else(is_near, qw, 1.0)
    near = 2.0 * ca.atan(sv / w_near) / sv
    far = 2.0 * (0.5 * np.pi - ca.atan(qw / sv)) / sv
    fac = ca.if_else(is_small, small, ca.if_else(is_near, near, far))
    return qx, qy, qz, fac


@functools.cache
def kernels() -> types.SimpleNamespace:
    """The kernel functions of :mod:`chainsat.dynamics.articulated` rebound for symbols.

    Returns a namespace with every compiled kernel (``rhs``, ``rhs_field``, ``kinematics``,
    ...) as a plain Python function whose calls go to the other rebound functions and whose
    ``np`` is CasADi's math. The code objects are the compiled kernels' own.
    """
    from numba.core.registry import CPUDispatcher

    env = dict(vars(ab))
    env["np"] = _CasadiMath
    out = {}
    for name, obj in vars(ab).items():
        if isinstance(obj, CPUDispatcher):
            f = obj.py_func
            out[name] = types.FunctionType(f.__code__, env, f.__name__, f.__defaults__,
                                           f.__closure__)
    out["_rotvec_factor"] = _rotvec_factor_sx
    env.update(out)
    return types.SimpleNamespace(**out)


def _objects(x, n: int | None = None) -> np.ndarray:
    """A 1-d object array of the scalars of a CasADi column (or of Python floats)."""
    n = x.numel() if n is None else n
    out = np.empty(n, dtype=object)
    for i in range(n):
        out[i] = x[i]
    return out


def _workspace(model: SpatialModel):
    n = model.n
    ws = np.zeros((n, ab.NW), dtype=object)
    IA = np.zeros((n, 36), dtype=object)
    tmp = np.zeros(ab.NTMP, dtype=object)
    return ws, IA, tmp


def _props(model: SpatialModel) -> np.ndarray:
    # Python floats, not numpy scalars: a numpy scalar on the left of a CasADi operand would
    # try to broadcast it as an array
    return np.array(model.props.tolist(), dtype=object)


def rhs_sx(model: SpatialModel, y, body_torque, hinge_torque, *, omega: float | None = None):
    """dy/dt of the three-dimensional chain on a circular orbit, as a CasADi expression.

    The compiled kernel :func:`chainsat.dynamics.articulated.rhs` evaluated on symbols.

    Parameters
    ----------
    model : SpatialModel
    y : casadi.SX or MX column (nq + nv)
        State (:mod:`chainsat.dynamics.coordinates`).
    body_torque : casadi column (3 n)
        External torque on each body about its mass centre, body components, N m, body by
        body.
    hinge_torque : casadi column (nv - 3)
        Torque per hinge degree of freedom, N m.
    omega : float, optional
        Orbital rate in place of the model's, rad/s (a tiny one is the gravity-free limit).

    Returns
    -------
    casadi column (nq + nv)
    """
    k = kernels()
    n, size = model.n, model.layout.size
    nh = model.layout.nv - 3
    ys = _objects(y, size)
    bt = _objects(body_torque, 3 * n).reshape(n, 3)
    ht = _objects(hinge_torque, nh) if nh else np.zeros(0, dtype=object)
    ws, IA, tmp = _workspace(model)
    out = np.zeros(size, dtype=object)
    w = model.omega if omega is None else float(omega)
    k.rhs(model.ints, _props(model), w, ys, bt, ht, ws, IA, tmp, out)
    return ca.vertcat(*out.tolist())


def body_rates_sx(model: SpatialModel, y):
    """Each body's angular velocity relative to F_t in its own components, (3 n) column."""
    k = kernels()
    ys = _objects(y, model.layout.size)
    ws, _, tmp = _workspace(model)
    k.kinematics(model.ints, _props(model), model.omega, ys, ws, tmp)
    rates = []
    for b in range(model.n):
        C = ws[b, ab.W_C:ab.W_C + 9].reshape(3, 3)
        w = ws[b, ab.W_W:ab.W_W + 3]
        rates += [C[0, i] * w[0] + C[1, i] * w[1] + C[2, i] * w[2] for i in range(3)]
    return ca.vertcat(*rates)


def quaternion_rows(model: SpatialModel) -> list[int]:
    """Start indices in q of every quaternion (B0's, then each ball joint's)."""
    lay = model.layout
    return [int(lay.q_start[k]) for k in range(lay.n) if lay.kinds[k] in ("base", "spherical")]


def qdot_sx(model: SpatialModel, q, v):
    """dq/dt: q' = q (0, w) / 2 for quaternions (body-component rates), the speeds otherwise.

    Linear in v (the collocation's time scaling relies on it); no norm-restoring term, the
    unit norm being a constraint of the optimization instead.
    """
    lay = model.layout
    nq = lay.nq
    parts = []
    for k in range(lay.n):
        qs, vs = int(lay.q_start[k]), int(lay.v_start[k]) - nq
        if lay.kinds[k] in ("base", "spherical"):
            qw, qx, qy, qz = q[qs], q[qs + 1], q[qs + 2], q[qs + 3]
            wx, wy, wz = v[vs], v[vs + 1], v[vs + 2]
            parts += [0.5 * (-qx * wx - qy * wy - qz * wz), 0.5 * (qw * wx + qy * wz - qz * wy),
                      0.5 * (qw * wy - qx * wz + qz * wx), 0.5 * (qw * wz + qx * wy - qy * wx)]
        else:
            parts += [v[vs + j] for j in range(int(lay.q_count[k]))]
    return ca.vertcat(*parts)


def spatial_dynamics(model: SpatialModel, *, omega: float | None = None) -> NLPDynamics:
    """The exact three-dimensional model as :class:`NLPDynamics` (implicit form a - f = 0).

    Parameters
    ----------
    model : SpatialModel
    omega : float, optional
        Orbital rate in place of the model's, rad/s.

    Returns
    -------
    NLPDynamics
        ``residual(q, v, a, u) = a - f(q, v, u)`` in rad/s^2 (so ``residual_scale`` is one);
        ``rates`` the body rates relative to F_t (body components) for body torques, the
        hinge speeds for hinge torques; no ``q_equality`` (see the comment in the code).
    """
    lay = model.layout
    n, nq, nv = lay.n, lay.nq, lay.nv
    nu = 3 * n + nv - 3
    q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("a", nv)
    u = ca.SX.sym("u", nu)
    y = ca.vertcat(q, v)
    f = rhs_sx(model, y, u[:3 * n], u[3 * n:], omega=omega)[nq:]
    residual = ca.Function("spatial_residual", [q, v, a, u], [a - f], ["q", "v", "a", "u"],
                           ["r"])
    qdot = ca.Function("spatial_qdot", [q, v], [qdot_sx(model, q, v)], ["q", "v"], ["qdot"])
    w = ca.vertcat(body_rates_sx(model, y), v[3:])
    rates = ca.Function("spatial_rates", [q, v], [w], ["q", "v"], ["w"])
    # No unit-norm equality: q' = q (0, w) / 2 is tangent to the unit sphere, so the norm
    # drifts only by the collocation's O(h^4) error, while an equality at every node would
    # force the rates to cancel that drift (measured on a single-body slew: 15 % more cost
    # and 166 IPOPT iterations instead of 6). The ends are unit by their bounds, the kernel
    # normalizes, and the result reports the largest norm error.
    return NLPDynamics(name="three-dimensional articulated-body model", n_q=nq, n_v=nv,
                       n_u=nu, residual=residual, residual_scale=np.ones(nv), qdot=qdot,
                       rates=rates, q_equality=None)
