"""State-space form of the linear model (Eq. 57a) and controllability from chosen actuators.

The linear model ``M phi'' + (C + G) phi' + K phi = B u`` (:class:`chainsat.linear.LinearModel`)
becomes ``x' = A x + B_s u`` with the state x = [phi, dphi/dt] (relative angles, rad and rad/s)
and the inputs u = [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)] (N m): external torques on each body
(Eq. 57b, G_E) and hinge torques on B_n with the reaction on B_(n-1) (G_H). Outputs are the
relative angles phi_p and the absolute angles phi_0p = sum_(q <= p) phi_q (Eq. 47).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from ..errors import ModelError
from ..linear import LinearModel

OUTPUT_KINDS = ("both", "relative", "absolute")


def _spatial(model: object) -> LinearModel | None:
    """The three-dimensional linear model if ``model`` is one (its signals are per axis)."""
    return model if isinstance(model, LinearModel) and model.is_spatial else None


def _bodies(model: object) -> Sequence[str]:
    return model.body_names if isinstance(model, LinearModel) else model  # type: ignore[return-value]


def input_names(body_names: Sequence[str] | LinearModel) -> list[str]:
    """Names of all inputs: planar ``G_E[<body>]`` then ``G_H[<inboard>-<outboard>]`` (2n - 1);
    for a three-dimensional :class:`LinearModel`, ``G_E[<body>].x|y|z`` (body axes) then one
    ``G_H[<inboard>-<outboard>].<dof>`` per hinge degree of freedom."""
    if _spatial(body_names) is not None:
        return list(body_names.input_names)  # type: ignore[union-attr]
    body_names = _bodies(body_names)
    names = [f"G_E[{b}]" for b in body_names]
    names += [f"G_H[{body_names[k - 1]}-{body_names[k]}]" for k in range(1, len(body_names))]
    return names


def default_actuators(n: int) -> list[int]:
    """The paper's Sec. VII actuators: G_E^0 on B0 and every hinge torque G_H^(n-1,n)."""
    return [0, *range(n, 2 * n - 1)]


def _spatial_groups(lin: LinearModel) -> dict[str, list[int]]:
    """Three-dimensional short names -> input indices: ``B0`` (its three body-torque axes),
    ``B0-B1`` and ``H1`` (every degree of freedom of that hinge)."""
    names = lin.input_names
    groups: dict[str, list[int]] = {}
    for k, name in enumerate(names):
        base = name.split("[", 1)[1].split("]", 1)[0]
        groups.setdefault(base, []).append(k)
    hinge_keys = [key for key in groups if "-" in key and names[groups[key][0]].startswith("G_H")]
    for j, key in enumerate(hinge_keys, start=1):
        groups[f"H{j}"] = groups[key]
    return groups


def aliases(body_names: Sequence[str] | LinearModel) -> dict[str, int]:
    """Every accepted name of every input -> its index in u (full names, B0, B0-B1, H1)."""
    if _spatial(body_names) is not None:
        return {name: k for k, name in enumerate(body_names.input_names)}  # type: ignore
    body_names = _bodies(body_names)
    n = len(body_names)
    out = {name: k for k, name in enumerate(input_names(body_names))}
    out.update({b: k for k, b in enumerate(body_names)})
    for k in range(1, n):
        out[f"{body_names[k - 1]}-{body_names[k]}"] = n - 1 + k
        out[f"H{k}"] = n - 1 + k
    return out


def resolve_actuators(body_names: Sequence[str] | LinearModel,
                      actuators: Sequence[str | int] | str | None) -> list[int]:
    """Indices into u of the chosen actuators.

    Parameters
    ----------
    body_names : sequence of str
        Body names, B0 first.
    actuators : sequence of str or int, str, or None
        ``None`` or ``"default"``: G_E^0 plus all hinge torques (Sec. VII). ``"all"``: every
        input. Otherwise a list (or comma-separated string) of input names (``G_E[B0]``,
        ``G_H[B0-B1]``), short names (``B0`` for the body torque on B0, ``B0-B1`` or ``H1``
        for the torque at hinge O_1), or integer indices into u.

    Returns
    -------
    list of int
        Sorted, unique indices.

    For a three-dimensional linear model the inputs are per axis and per hinge degree of
    freedom; ``B0`` then names B0's three body-torque axes and ``B0-B1`` (or ``H1``) every
    degree of freedom of that hinge; the default is B0's three axes and every hinge.
    """
    lin3 = _spatial(body_names)
    if lin3 is not None:
        return _resolve_spatial(lin3, actuators)
    body_names = _bodies(body_names)
    n = len(body_names)
    names = input_names(body_names)
    if actuators is None or (isinstance(actuators, str) and actuators.strip() == "default"):
        return default_actuators(n)
    if isinstance(actuators, str):
        if actuators.strip() == "all":
            return list(range(2 * n - 1))
        actuators = [a.strip() for a in actuators.split(",") if a.strip()]
    short = aliases(body_names)
    out: list[int] = []
    for a in actuators:
        if isinstance(a, int | np.integer) and not isinstance(a, bool):
            if not 0 <= int(a) < 2 * n - 1:
                raise ModelError("actuators", a, f"index must be in 0..{2 * n - 2}")
            out.append(int(a))
        elif isinstance(a, str) and a in short:
            out.append(short[a])
        else:
            raise ModelError("actuators", a, "unknown actuator; use one of "
                             + ", ".join(names) + " (or B0, B0-B1, H1, an index)")
    if not out:
        raise ModelError("actuators", list(actuators), "choose at least one actuator")
    return sorted(set(out))


def _resolve_spatial(lin: LinearModel, actuators) -> list[int]:
    names = lin.input_names
    groups = _spatial_groups(lin)
    if actuators is None or (isinstance(actuators, str) and actuators.strip() == "default"):
        return sorted(groups[lin.body_names[0]] + [k for k, a in enumerate(names)
                                                   if a.startswith("G_H")])
    if isinstance(actuators, str):
        if actuators.strip() == "all":
            return list(range(len(names)))
        actuators = [a.strip() for a in actuators.split(",") if a.strip()]
    out: list[int] = []
    for a in actuators:
        if isinstance(a, int | np.integer) and not isinstance(a, bool):
            if not 0 <= int(a) < len(names):
                raise ModelError("actuators", a, f"index must be in 0..{len(names) - 1}")
            out.append(int(a))
        elif isinstance(a, str) and a in names:
            out.append(names.index(a))
        elif isinstance(a, str) and a in groups:
            out.extend(groups[a])
        else:
            shown = ", ".join(names[:6]) + (", ..." if len(names) > 6 else "")
            raise ModelError("actuators", a, f"unknown actuator; use one of {shown} (or B0, "
                             "B0-B1, H1 for all axes of a body or hinge, or an index)")
    if not out:
        raise ModelError("actuators", list(actuators), "choose at least one actuator")
    return sorted(set(out))


def _speed_name(coordinate: str) -> str:
    """``rot[B0].x`` -> ``w[B0].x``; ``q[B0-B1].q1`` -> ``dq[B0-B1].q1``."""
    return ("w" + coordinate[3:]) if coordinate.startswith("rot[") else "d" + coordinate


def state_names(body_names: Sequence[str] | LinearModel) -> list[str]:
    """``phi[<body>]`` (rad) then ``dphi[<body>]`` (rad/s), relative angles and rates; for a
    three-dimensional model its minimal coordinates (``rot[B].x`` small rotations in body
    axes, ``q[Bi-Bj].q1`` hinge angles, rad) then their rates (``w[...]``, ``dq[...]``)."""
    lin3 = _spatial(body_names)
    if lin3 is not None:
        return list(lin3.dof_names) + [_speed_name(c) for c in lin3.dof_names]
    body_names = _bodies(body_names)
    return [f"phi[{b}]" for b in body_names] + [f"dphi[{b}]" for b in body_names]


def output_matrix(n: int | LinearModel, outputs: str = "both") -> np.ndarray:
    """C for y = C x: relative angles phi, absolute angles phi_0p = T phi (Eq. 47), or both.

    For a three-dimensional model: its minimal coordinates ("relative") and each body's small
    rotation from F_t in F_t axes ("absolute", the angular-velocity Jacobian applied to the
    coordinates)."""
    if outputs not in OUTPUT_KINDS:
        raise ModelError("outputs", outputs, f"must be one of {', '.join(OUTPUT_KINDS)}")
    lin3 = _spatial(n)
    if lin3 is not None:
        m = lin3.n
        Jw = lin3.body_jacobians[0]  # (bodies, 3, nv)
        rel = np.hstack([np.eye(m), np.zeros((m, m))])
        absolute = np.hstack([Jw.reshape(-1, m), np.zeros((Jw.shape[0] * 3, m))])
        return {"both": np.vstack([rel, absolute]), "relative": rel,
                "absolute": absolute}[outputs]
    T = np.tril(np.ones((n, n)))
    rel = np.hstack([np.eye(n), np.zeros((n, n))])
    absolute = np.hstack([T, np.zeros((n, n))])
    return {"both": np.vstack([rel, absolute]), "relative": rel, "absolute": absolute}[outputs]


def output_names(body_names: Sequence[str] | LinearModel, outputs: str = "both") -> list[str]:
    """``phi_rel[<body>]`` relative and/or ``phi_abs[<body>]`` absolute angle outputs (rad).

    Distinct from the state names (``phi[B]``, ``dphi[B]``), and not ``theta``, which is the
    orbital angle everywhere else in chainsat; the absolute angle is the paper's phi_0p. For a
    three-dimensional model: ``y_`` + each coordinate name, and ``att[<body>].t1|t2|t3``, the
    body's small rotation from F_t about its axes.
    """
    lin3 = _spatial(body_names)
    if lin3 is not None:
        rel = [f"y_{c}" for c in lin3.dof_names]
        absolute = [f"att[{b}].{t}" for b in lin3.body_names for t in ("t1", "t2", "t3")]
        return {"both": rel + absolute, "relative": rel, "absolute": absolute}[outputs]
    body_names = _bodies(body_names)
    rel = [f"phi_rel[{b}]" for b in body_names]
    absolute = [f"phi_abs[{b}]" for b in body_names]
    return {"both": rel + absolute, "relative": rel, "absolute": absolute}[outputs]


def to_statespace(lin: LinearModel, actuators: Sequence[str | int] | str | None = "all",
                  outputs: str = "both", name: str | None = None) -> ct.StateSpace:
    """The linear model as a python-control ``StateSpace`` with named signals.

    Parameters
    ----------
    lin : LinearModel
        From :func:`chainsat.linearize` (Eq. 57a with dampers, springs, gyroscopic terms).
    actuators : sequence, str or None
        Inputs to keep (see :func:`resolve_actuators`); ``"all"`` (default) keeps all 2n - 1.
    outputs : {"both", "relative", "absolute"}
        Relative angles ``phi_rel[B]``, absolute angles ``phi_abs[B]`` (phi_0p, Eq. 47) or
        both.
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        States ``phi[B]`` (rad), ``dphi[B]`` (rad/s); inputs ``G_E[B]``, ``G_H[Bi-Bj]`` (N m).
        Three-dimensional models: states ``rot[B]_x`` (small rotations, body axes, rad),
        ``q[Bi-Bj]_q1`` (hinge angles) and their rates ``w[...]``, ``dq[...]``; inputs
        ``G_E[B]_x|y|z`` (body axes) and ``G_H[Bi-Bj]_<dof>``; outputs ``y_<state>`` and
        ``att[B]_t1|t2|t3`` (each body's small rotation from F_t). python-control keeps '.'
        for subsystem signals, hence '_' before the axis.
    """
    idx = resolve_actuators(lin, actuators)
    A, B = lin.state_matrices()
    C = output_matrix(lin if lin.is_spatial else lin.n, outputs)
    all_inputs = input_names(lin)
    # python-control reserves '.' for subsystem.signal: axis suffixes become '_x', '_q1'
    def label(names: list[str]) -> list[str]:
        return [s.replace(".", "_") for s in names]

    return ct.ss(A, B[:, idx], C, np.zeros((C.shape[0], len(idx))),
                 states=label(state_names(lin)),
                 inputs=label([all_inputs[k] for k in idx]),
                 outputs=label(output_names(lin, outputs)),
                 name=name or "chainsat")


def normalized_state_matrices(lin: LinearModel) -> tuple[np.ndarray, np.ndarray, float]:
    """(A, B, w) of x~ = [phi, dphi/w] in time w t, with B's columns scaled to unit norm.

    Angles and rates of a chain in orbit differ by the orbital rate (~1e-3 rad/s); rank tests
    on the SI matrices would mix 1 with 1e-6. ``w`` is the largest of Omega and the modal
    rates (1 when both vanish).
    """
    A, B = lin.state_matrices()
    n = lin.n
    lam = np.abs(np.linalg.eigvals(A))
    w = float(max(lin.omega, lam.max() if lam.size else 0.0))
    if not w > 0.0:
        w = 1.0
    S = np.diag(np.concatenate([np.ones(n), np.full(n, 1.0 / w)]))
    As = S @ A @ np.linalg.inv(S) / w
    Bs = S @ B / w
    norms = np.linalg.norm(Bs, axis=0)
    Bs = Bs / np.where(norms > 0.0, norms, 1.0)
    return As, Bs, w


@dataclass(frozen=True)
class Controllability:
    """Controllability of the linear model from a subset of actuators (PBH test).

    Attributes
    ----------
    actuators : list of str
        The inputs used.
    rank : int
        Rank of the controllable subspace (dimension 2n minus the uncontrollable modes).
    n_states : int
        2n.
    uncontrollable : (k,) complex array
        Eigenvalues of A (rad/s) whose modes the actuators cannot move.
    margin : (2n,) array
        For each eigenvalue, the smallest singular value of the normalized [A - lam I, B]
        divided by its largest: 0 for an uncontrollable mode, near 1 for a well-driven one.
    """

    actuators: list[str]
    rank: int
    n_states: int
    eigenvalues: np.ndarray
    uncontrollable: np.ndarray
    margin: np.ndarray

    @property
    def controllable(self) -> bool:
        """True if every mode can be steered."""
        return self.rank == self.n_states

    def __repr__(self) -> str:
        verdict = "controllable" if self.controllable else (
            f"{len(self.uncontrollable)} uncontrollable modes")
        return (f"Controllability({len(self.actuators)} actuators: rank {self.rank}/"
                f"{self.n_states}, {verdict}, weakest margin {self.margin.min():.3g})")

    def __str__(self) -> str:
        acts = ", ".join(self.actuators)
        if self.controllable:
            return (f"controllable from {acts}: rank {self.rank}/{self.n_states} "
                    f"(weakest mode margin {self.margin.min():.3g})")
        lam = ", ".join(f"{x.real:+.3e}{x.imag:+.3e}j" for x in self.uncontrollable)
        return (f"NOT controllable from {acts}: rank {self.rank}/{self.n_states}; "
                f"uncontrollable eigenvalues (rad/s): {lam}")


def controllable_dimension(A: np.ndarray, B: np.ndarray, tol: float = 1e-8) -> int:
    """Dimension of the controllable subspace of (A, B) by a block-Arnoldi staircase.

    Each step orthogonalizes A times the newest block against the subspace found so far
    (twice, for stability) and keeps the directions whose singular values exceed ``tol``
    times the norm of [A, B]; the subspace is complete when no new direction appears.

    Parameters
    ----------
    A : (m, m) array
    B : (m, k) array
    tol : float
        Relative threshold.

    Returns
    -------
    int
    """
    m = A.shape[0]
    scale = max(np.linalg.norm(A, 2), np.linalg.norm(B, 2), np.finfo(float).tiny)
    U, s, _ = np.linalg.svd(B, full_matrices=False)
    block = U[:, s > tol * scale]
    Q = block
    while block.shape[1] and Q.shape[1] < m:
        W = A @ block
        for _ in range(2):
            W = W - Q @ (Q.T @ W)
        U, s, _ = np.linalg.svd(W, full_matrices=False)
        block = U[:, s > tol * scale]
        Q = np.hstack([Q, block])
    return int(min(Q.shape[1], m))


def controllability(lin: LinearModel, actuators: Sequence[str | int] | str | None = None,
                    tol: float = 1e-8) -> Controllability:
    """Which modes of the linear model the chosen actuators can steer (Popov-Belevitch-Hautus).

    A mode with eigenvalue lam is uncontrollable iff rank [A - lam I, B] < 2n. The test runs on
    the normalized matrices of :func:`normalized_state_matrices` so the tolerance is relative.

    Parameters
    ----------
    lin : LinearModel
    actuators : see :func:`resolve_actuators` (default: G_E^0 and every hinge torque).
    tol : float
        Relative singular-value threshold.

    Returns
    -------
    Controllability
    """
    idx = resolve_actuators(lin, actuators)
    As, Bs, w = normalized_state_matrices(lin)
    Bs = Bs[:, idx]
    n2 = As.shape[0]
    eig = np.linalg.eigvals(As)
    margin = np.empty(n2)
    for k, lam in enumerate(eig):
        s = np.linalg.svd(np.hstack([As - lam * np.eye(n2), Bs]), compute_uv=False)
        margin[k] = s[-1] / max(s[0], 1.0)
    # Dimension of the controllable subspace by an orthogonal block-Krylov (staircase)
    # iteration: the Kalman matrix [B, AB, ..., A^(2n-1) B] itself is numerically
    # rank-deficient for long chains even when every mode passes the PBH test.
    rank = controllable_dimension(As, Bs, tol)
    bad = eig[margin < tol] * w
    names = input_names(lin)
    return Controllability([names[k] for k in idx], rank, n2, eig * w, bad, margin)
