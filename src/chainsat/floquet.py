"""Periodic solutions and Floquet stability on an eccentric orbit.

On an eccentric orbit the local vertical is no longer an equilibrium: the orbital frame turns
unevenly and the gravity gradient pulses with mu / r^3, so the chain is driven once per orbit.
Its steady state is a periodic solution of period T = 2 pi / n (one orbit); its stability is
decided by the Floquet multipliers, the eigenvalues of the monodromy matrix (the linearized
one-orbit map). :func:`floquet` finds the periodic solution by Newton shooting on the
one-orbit map in minimal coordinates (rotation vectors for quaternions), starting from the
vertical rest state: the first Newton step from there is the linear forced response. The
monodromy is the Jacobian of the one-orbit map by central differences of perturbed flows.

Two routes compute it. ``monodromy="batched"`` (default) integrates the periodic-solution
candidate and its 2 x 2 nv perturbed copies as one state in one call of the compiled DOP853
loop (:func:`chainsat.dynamics.articulated.rhs_orbit_args`, the true anomaly riding along):
every copy takes the same steps, so the differences are those of one smooth discrete map
(internal numerical differentiation) and carry no step-size-control noise; one call gives
both the Newton residual and the Jacobian. ``monodromy="differences"`` integrates each flow
separately through :func:`chainsat.simulation.spatial.simulate_spatial` (any solver, SciPy's
included). On a planar chain the batched route iterates on the in-plane coordinates only
(:func:`in_plane_coordinates`) and takes the block-diagonal monodromy from one final batch.

On a circular orbit the periodic solution is the equilibrium and the multipliers are
exp(lambda T) for the eigenvalues lambda of the linear model: exp(+-2 pi i f) for a mode of f
cycles per orbit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from . import rotations as rt
from .dynamics import articulated as ab
from .dynamics import spatial_linear as sl
from .dynamics.spatial_linear import to_minimal
from .dynamics.spatial_model import SpatialModel
from .errors import ModelError, SimulationError
from .hooks import callable_module
from .model import Spacecraft
from .simulation.spatial import OutputTimes, Solver, orbit_args, simulate_spatial

#: how :func:`floquet` computes the monodromy matrix
MONODROMY = ("batched", "differences")
#: the batched route's Newton steps are at most this long, and its candidates stay within
#: REACH of the vertical (minimal coordinates in rad, speeds in orbital rates)
STEP_MAX = 0.5
REACH = math.pi
#: one orbit of a libration takes some hundred steps; more means the flow tumbles
ORBIT_STEPS = 100_000
#: quasi-Newton steps without a 10 % gain on the best residual before giving up
STALL = 6


@dataclass(frozen=True)
class FloquetResult:
    """A periodic solution of period one orbit and its Floquet multipliers.

    Attributes
    ----------
    spacecraft : Spacecraft
    y0 : (nq + nv,) state at t = 0 on the periodic solution
    multipliers : (2 nv,) complex Floquet multipliers, largest modulus first
    residual : float
        Largest |x(T) - x(0)| in minimal coordinates (rad, and rad per radian of orbit).
    iterations : int
        Newton iterations used.
    peak_deg : (n, 3) array
        Largest |pitch|, |roll|, |yaw| of each body over the periodic solution, deg (NaN
        when :func:`floquet` was asked for no peaks).
    """

    spacecraft: Spacecraft
    y0: np.ndarray
    multipliers: np.ndarray
    residual: float
    iterations: int
    peak_deg: np.ndarray
    tolerance: float = 1e-6

    def __repr__(self) -> str:
        return (f"<FloquetResult {self.spacecraft.name}: e = "
                f"{self.spacecraft.orbit.eccentricity:g}, max |multiplier| = "
                f"{np.max(np.abs(self.multipliers)):.6g}; {self.verdict()}>")

    @property
    def stable(self) -> bool:
        """No multiplier outside the unit circle (beyond ``tolerance``)."""
        return bool(np.max(np.abs(self.multipliers)) <= 1.0 + self.tolerance)

    def kinds(self) -> list[str]:
        """Per multiplier: "inside", "on the circle", or how it leaves the circle: "+1"
        (divergence), "-1" (parametric resonance, period doubling), "complex" (flutter)."""
        out = []
        for mu in self.multipliers:
            r = abs(mu)
            if r <= 1.0 - self.tolerance:
                out.append("inside")
            elif r <= 1.0 + self.tolerance:
                out.append("on the circle")
            elif abs(mu.imag) <= self.tolerance * r:
                out.append("+1" if mu.real > 0 else "-1")
            else:
                out.append("complex")
        return out

    def verdict(self) -> str:
        """One line: stable, or which multiplier leaves the unit circle and how."""
        if self.stable:
            return "stable: every Floquet multiplier lies on or inside the unit circle"
        kinds = self.kinds()
        words = {"+1": "divergence (a real multiplier > 1)",
                 "-1": "parametric resonance (a real multiplier < -1: period doubling)",
                 "complex": "flutter (a complex pair outside the unit circle)"}
        found = [words[k] for k in ("-1", "+1", "complex") if k in kinds]
        worst = float(np.max(np.abs(self.multipliers)))
        return (f"UNSTABLE: {'; '.join(found)}; largest |multiplier| {worst:.6g}, growth "
                f"x{worst:.4g} per orbit")

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {
            "eccentricity": self.spacecraft.orbit.eccentricity,
            "multipliers_real": self.multipliers.real.tolist(),
            "multipliers_imag": self.multipliers.imag.tolist(),
            "multiplier_modulus": np.abs(self.multipliers).tolist(),
            "kinds": self.kinds(), "stable": self.stable, "verdict": self.verdict(),
            "residual": self.residual, "iterations": self.iterations,
            "peak_deg": {name: dict(zip(("pitch", "roll", "yaw"), map(float, row),
                                        strict=True))
                         for name, row in zip(self.spacecraft.body_names, self.peak_deg,
                                              strict=True)},
        }


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of (..., 4) quaternion arrays."""
    w1, x1, y1, z1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    w2, x2, y2, z2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    out[..., 1] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    out[..., 2] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    out[..., 3] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    return out


def _axis_quat(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(c, 4) quaternions of rotations by ``angle`` (c,) about the unit ``axis``."""
    return np.concatenate([np.cos(0.5 * angle)[:, None],
                           np.sin(0.5 * angle)[:, None] * np.asarray(axis)[None, :]], axis=1)


@njit(cache=True, nogil=True)
def _states_kernel(X: np.ndarray, scale: np.ndarray, y_ref: np.ndarray, blocks: np.ndarray,
                   nq: int, nv: int) -> np.ndarray:
    """:meth:`_BatchedFlow.states` for all rows at once (blocks: rows of position start in
    y, start in x, count, ball flag)."""
    c = X.shape[0]
    Y = np.empty((c, y_ref.shape[0]))
    for i in range(c):
        Y[i] = y_ref
        for m in range(nv):
            Y[i, nq + m] = X[i, nv + m] * scale[nv + m]
        for b in range(blocks.shape[0]):
            qs, j, nd, ball = blocks[b, 0], blocks[b, 1], blocks[b, 2], blocks[b, 3]
            if ball == 0:
                for m in range(nd):
                    Y[i, qs + m] += X[i, j + m] * scale[j + m]
                continue
            t1, t2, t3 = X[i, j] * scale[j], X[i, j + 1] * scale[j + 1], X[i, j + 2] * scale[j + 2]
            a = math.sqrt(t1 * t1 + t2 * t2 + t3 * t3)
            half = 0.5 - a * a / 48.0 if a < 1e-8 else math.sin(0.5 * a) / a
            w2, x2, y2, z2 = math.cos(0.5 * a), half * t1, half * t2, half * t3
            w1, x1, y1, z1 = y_ref[qs], y_ref[qs + 1], y_ref[qs + 2], y_ref[qs + 3]
            w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
            x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
            y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
            z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
            norm = math.sqrt(w * w + x * x + y * y + z * z)
            Y[i, qs], Y[i, qs + 1], Y[i, qs + 2], Y[i, qs + 3] = (w / norm, x / norm, y / norm,
                                                                  z / norm)
    return Y


@njit(cache=True, nogil=True)
def _minimal_kernel(Y: np.ndarray, scale: np.ndarray, y_ref: np.ndarray, blocks: np.ndarray,
                    nq: int, nv: int) -> np.ndarray:
    """:meth:`_BatchedFlow.minimal` for all rows at once."""
    c = Y.shape[0]
    X = np.empty((c, 2 * nv))
    for i in range(c):
        for m in range(nv):
            X[i, nv + m] = Y[i, nq + m] / scale[nv + m]
        for b in range(blocks.shape[0]):
            qs, j, nd, ball = blocks[b, 0], blocks[b, 1], blocks[b, 2], blocks[b, 3]
            if ball == 0:
                for m in range(nd):
                    X[i, j + m] = (Y[i, qs + m] - y_ref[qs + m]) / scale[j + m]
                continue
            w2, x2, y2, z2 = Y[i, qs], Y[i, qs + 1], Y[i, qs + 2], Y[i, qs + 3]
            norm = math.sqrt(w2 * w2 + x2 * x2 + y2 * y2 + z2 * z2)
            w2, x2, y2, z2 = w2 / norm, x2 / norm, y2 / norm, z2 / norm
            w1, x1, y1, z1 = y_ref[qs], -y_ref[qs + 1], -y_ref[qs + 2], -y_ref[qs + 3]
            w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
            x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
            y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
            z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
            if w < 0:
                w, x, y, z = -w, -x, -y, -z
            sv = math.sqrt(x * x + y * y + z * z)
            fac = 2.0 if sv < 1e-12 else 2.0 * math.atan2(sv, w) / sv
            X[i, j] = fac * x / scale[j]
            X[i, j + 1] = fac * y / scale[j + 1]
            X[i, j + 2] = fac * z / scale[j + 2]
    return X


def in_plane_coordinates(sc: Spacecraft, model: SpatialModel, y_ref: np.ndarray
                         ) -> np.ndarray | None:
    """Indices of the in-plane minimal coordinates and speeds (pitch of B0 and the hinge
    angles, then their rates) when the chain and its vertical reference are planar, else None.

    Planar means every hinge a revolute about t3, every l and c in the t1-t2 plane and no
    products of inertia I13, I23 (:attr:`Spacecraft.is_planar` without its circular orbit):
    an eccentric orbit stays in its plane, so the out-of-plane coordinates remain exactly zero
    (an invariant subspace) and the mirror through the orbit plane maps flows onto flows.

    Parameters
    ----------
    sc : Spacecraft
    model : SpatialModel
        Its three-dimensional model.
    y_ref : (nq + nv,) array
        The reference state the minimal coordinates are taken about (the vertical).

    Returns
    -------
    (2 (N + 1),) int array or None
        Positions of the in-plane entries among the 2 nv minimal coordinates and speeds.
    """
    lay = model.layout
    if not sc.is_chain or not all(h.is_planar for h in sc.hinges):
        return None
    for body in sc.bodies:
        inertia = np.array(body.inertia)
        if body.l[2] != 0.0 or body.c[2] != 0.0 or inertia[0, 2] != 0.0 \
                or inertia[1, 2] != 0.0:
            return None
    if lay.kinds[0] != "base" or any(k != "revolute" for k in lay.kinds[1:]) \
            or np.any(y_ref[1:3] != 0.0):  # B0 turned about t3 only
        return None
    pos = [2] + [int(3 + j) for j in range(lay.nv - 3)]
    return np.array(pos + [lay.nv + j for j in pos])


class _BatchedFlow:
    """The one-orbit map of states and their perturbed copies in one compiled integration;
    minimal coordinates (rotation vectors about ``y_ref``, scaled by ``scale``) converted for
    all copies at once."""

    def __init__(self, sc: Spacecraft, model: SpatialModel, y_ref: np.ndarray,
                 scale: np.ndarray, solver: Solver, step: float) -> None:
        lay = model.layout
        self.model, self.y_ref, self.scale, self.step = model, y_ref, scale, step
        self.solver, self.orbit = solver, sc.orbit
        self.data = model.create_data(float)
        self.args = orbit_args(model, sc.orbit, 0.0, np.zeros((lay.n, 3)),
                               np.zeros(lay.nv - 3), self.data)
        self.atol1 = np.full(lay.size, solver.atol)
        self.atol1[lay.nq:] *= model.omega
        self.period = 2.0 * math.pi / model.omega
        # per body: (position slice in y, slice in x, ball or not)
        self.blocks = []
        j = 0
        for k in range(lay.n):
            qs, nd = lay.q_start[k], lay.v_count[k]
            ball = lay.kinds[k] in ("base", "spherical")
            self.blocks.append((qs, j, nd, ball))
            j += nd
        self.block_table = np.array(self.blocks, dtype=np.int64).reshape(-1, 4)
        self.y_ref = np.ascontiguousarray(y_ref, dtype=float)
        self.scale = np.ascontiguousarray(scale, dtype=float)

    def states(self, X: np.ndarray) -> np.ndarray:
        """(c, nq + nv) unit-quaternion states of the (c, 2 nv) scaled minimal points."""
        lay = self.model.layout
        return _states_kernel(np.ascontiguousarray(X, dtype=float), self.scale, self.y_ref,
                              self.block_table, lay.nq, lay.nv)

    def minimal(self, Y: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`states` ((c, nq + nv) -> (c, 2 nv), scaled)."""
        lay = self.model.layout
        return _minimal_kernel(np.ascontiguousarray(Y), self.scale, self.y_ref,
                               self.block_table, lay.nq, lay.nv)

    def body_quaternions(self, Y: np.ndarray) -> np.ndarray:
        """(c, n, 4) body -> F_t quaternions of the (c, nq + nv) states, w >= 0 (what
        :attr:`SpatialSimulationResult.quaternion` gives, for all states at once)."""
        lay = self.model.layout
        q = np.empty((Y.shape[0], lay.n, 4))
        q[:, 0] = Y[:, 0:4] / np.linalg.norm(Y[:, 0:4], axis=1)[:, None]
        for k in range(1, lay.n):
            s, kind = lay.q_start[k], lay.kinds[k]
            if kind == "spherical":
                rel = Y[:, s:s + 4] / np.linalg.norm(Y[:, s:s + 4], axis=1)[:, None]
            elif kind in ("revolute", "universal"):
                rel = _axis_quat(lay.axes[k, 0], Y[:, s])
                if kind == "universal":
                    rel = _qmul(rel, _axis_quat(lay.axes[k, 1], Y[:, s + 1]))
            else:
                rel = np.tile([1.0, 0.0, 0.0, 0.0], (Y.shape[0], 1))
            q[:, k] = _qmul(q[:, lay.parent[k]], rel)
        return np.where(q[..., :1] < 0, -q, q)

    def integrate(self, Y0: np.ndarray, t_eval: np.ndarray) -> np.ndarray:
        """(len(t_eval), c, nq + nv) states of the (c, nq + nv) copies, integrated together."""
        from .fast import integrator as fi

        c, size = Y0.shape
        y0 = np.concatenate([Y0.ravel(), [self.orbit.true_anomaly]])
        atol = np.concatenate([np.tile(self.atol1, c), [self.solver.atol]])
        res = fi.run(ab.rhs_orbit_args, self.args, y0, t_eval, self.solver.rtol, atol,
                     max_steps=min(self.solver.max_steps, ORBIT_STEPS))
        if res.status == fi.INTERRUPTED:  # Ctrl-C or SIGTERM: the caller's to handle
            raise KeyboardInterrupt
        if res.status != fi.OK:
            raise SimulationError(f"one-orbit flow failed: {res.message}")
        return res.y[:, :-1].reshape(len(t_eval), c, size)

    def map(self, X: np.ndarray) -> np.ndarray:
        """The one-orbit map of the (c, 2 nv) points, integrated as one batch."""
        end = self.integrate(self.states(X), np.array([0.0, self.period]))[-1]
        return self.minimal(end)

    def jacobian(self, x: np.ndarray, mapped: np.ndarray) -> np.ndarray:
        """Forward-difference Jacobian at ``x`` whose map ``mapped`` is known (one batch of
        the perturbed copies only; the same steps as the unperturbed flow up to round-off
        of the step-size control)."""
        E = self.step * np.eye(x.shape[0])
        return (self.map(x + E) - mapped).T / self.step

    def map_and_jacobian(self, x: np.ndarray, central: bool) -> tuple[np.ndarray, np.ndarray]:
        """The one-orbit map at ``x`` and its Jacobian from copies started at x + step e_j
        (forward differences) or also at x - step e_j (central), all in one batch."""
        dim = x.shape[0]
        E = self.step * np.eye(dim)
        X = np.vstack([x, x + E, x - E] if central else [x, x + E])
        mapped = self.map(X)
        if central:
            J = (mapped[1:dim + 1] - mapped[dim + 1:]).T / (2.0 * self.step)
        else:
            J = (mapped[1:] - mapped[0]).T / self.step
        return mapped[0], J


def floquet(sc: Spacecraft, solver: Solver | None = None, tol: float = 1e-9,
            max_iter: int = 12, step: float = 1e-6,
            monodromy: str = "batched", peaks: bool = True,
            progress: bool = False, guess: np.ndarray | None = None) -> FloquetResult:
    """Periodic solution of period one orbit and its Floquet multipliers.

    Parameters
    ----------
    sc : Spacecraft
        Any model (planar or three-dimensional, chain or tree), any eccentricity.
    solver : Solver, optional
        Integrator settings (default DOP853, rtol 1e-11, atol 1e-13).
    tol : float
        Newton tolerance on the periodicity residual (rad; speeds per radian of orbit).
    max_iter : int
        Newton iterations at most (the batched route takes up to twice as many of its
        cheaper quasi-Newton steps).
    step : float
        Perturbation of the central differences for the monodromy.
    monodromy : {"batched", "differences"}
        All perturbed flows in one compiled integration (needs DOP853 and a backend other
        than ``scipy``; with those the ``differences`` route is taken), or one
        :func:`~chainsat.simulation.spatial.simulate_spatial` run per flow.
    peaks : bool
        Whether to integrate the periodic solution once more for ``peak_deg`` (NaN if not:
        a stability chart needs only the multipliers).
    progress : bool
        Show the shooting iterations and the periodicity residual on stderr (a terminal's
        progress bar; ``chainsat stability`` turns it on when stderr is a terminal).
    guess : array, optional
        A state (the layout of :mod:`chainsat.dynamics.coordinates`) to start the shooting
        from instead of rest on the vertical: the ``y0`` of a periodic solution of a nearby
        model, for continuation (a stability chart continues from its neighbours).

    Returns
    -------
    FloquetResult

    Raises
    ------
    SimulationError
        If Newton's method does not converge (e.g. near a resonance with no nearby periodic
        solution).
    """
    solver = solver or Solver(rtol=1e-11, atol=1e-13)
    if monodromy not in MONODROMY:
        raise ModelError("monodromy", monodromy, f"must be one of {', '.join(MONODROMY)}")
    model = SpatialModel.from_spacecraft(sc)
    lay = model.layout
    nv = lay.nv
    n = model.omega
    y_ref, _ = sl.equilibrium(model, max_iter=0)
    T = 2.0 * math.pi / n
    scale = np.concatenate([np.ones(nv), np.full(nv, n)])
    times = OutputTimes(t=(T,))

    def flow_map(x: np.ndarray) -> np.ndarray:
        xs = x * scale
        y0 = sl.from_minimal(model, y_ref, xs[:nv], xs[nv:])
        res = simulate_spatial(sc, times, solver, y0=lay.normalize(y0), progress=False)
        if res.status == "interrupted":  # Ctrl-C or SIGTERM: the caller's to handle
            raise KeyboardInterrupt
        if not res.complete:
            raise SimulationError(f"one-orbit flow failed: {res.message}")
        return to_minimal(model, y_ref, res.y[-1]) / scale

    def jacobian(x: np.ndarray) -> np.ndarray:
        J = np.empty((2 * nv, 2 * nv))
        for j in range(2 * nv):
            dx = np.zeros(2 * nv)
            dx[j] = step
            J[:, j] = (flow_map(x + dx) - flow_map(x - dx)) / (2 * step)
        return J

    x = np.zeros(2 * nv)
    residual = np.inf
    iterations = 0
    J = None
    if guess is not None:
        guess = np.asarray(guess, dtype=float)
        if guess.shape != (lay.size,):
            raise ModelError("guess", guess.shape, "must be one state of the model's layout")
        x = to_minimal(model, y_ref, lay.normalize(guess)) / scale
    if monodromy == "batched" and solver.method == "DOP853" and solver.backend != "scipy":
        return _floquet_batched(sc, model, y_ref, scale, solver, tol, max_iter, step, peaks,
                                progress=progress, x0=x)
    bar = _ShootingProgress(max_iter, progress)
    for it in range(1, max_iter + 1):
        iterations = it
        F = flow_map(x) - x
        residual = float(np.max(np.abs(F)))
        bar.show(it, residual)
        if residual <= tol:
            break
        J = jacobian(x)
        x = x - np.linalg.solve(J - np.eye(2 * nv), F)
    else:
        bar.close()
        _not_converged(max_iter, residual)
    bar.close()
    if J is None or residual > 0.0:
        J = jacobian(x)
    mult = np.linalg.eigvals(J)
    mult = mult[np.argsort(-np.abs(mult))]
    xs = x * scale
    y0 = lay.normalize(sl.from_minimal(model, y_ref, xs[:nv], xs[nv:]))
    if peaks:
        one = simulate_spatial(sc, OutputTimes(1.0, 200), solver, y0=y0, progress=False)
        peak = np.max(np.abs(one.euler_deg), axis=0)
    else:
        peak = np.full((lay.n, 3), np.nan)
    return FloquetResult(sc, y0, mult, residual, iterations, peak)


class _ShootingProgress:
    """The Newton iterations and the periodicity residual on a terminal (a tqdm bar), or
    nothing."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.bar = None
        if enabled:
            import sys

            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="Newton shooting", unit="iteration",
                            file=sys.stderr, leave=False, dynamic_ncols=True)

    def show(self, iteration: int, residual: float) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"residual {residual:.3g}")  # each one takes an orbit
            self.bar.update(max(0, min(iteration, self.bar.total) - self.bar.n))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _not_converged(max_iter: int, residual: float) -> None:
    raise SimulationError(f"Newton shooting did not converge in {max_iter} iterations "
                          f"(periodicity residual {residual:.3g}); a resonance may leave "
                          "no periodic solution near the vertical")


def _floquet_batched(sc: Spacecraft, model: SpatialModel, y_ref: np.ndarray,
                     scale: np.ndarray, solver: Solver, tol: float, max_iter: int,
                     step: float, peaks: bool = True, planar: bool = True,
                     progress: bool = False, x0: np.ndarray | None = None) -> FloquetResult:
    """:func:`floquet` by batches of the compiled flow.

    Newton's method on the one-orbit map with Broyden's update of its Jacobian: one batch
    gives the map and a forward-difference Jacobian, then each iteration integrates only the
    candidate (the Jacobian is refreshed by a batch when the residual stops halving). The
    multipliers come from a central-difference batch at the periodic solution.

    A planar chain (``planar`` and :func:`in_plane_coordinates`) iterates on its in-plane
    coordinates only, the out-of-plane ones staying exactly zero. Its monodromy is then block
    diagonal (the mirror through the orbit plane keeps the in-plane map even and the
    out-of-plane map odd in the out-of-plane coordinates): both blocks come from one final
    batch, the in-plane one by central differences and the out-of-plane one by forward
    differences, which the oddness makes central ones."""
    flow = _BatchedFlow(sc, model, y_ref, scale, solver, step)
    full = 2 * model.layout.nv
    sub = in_plane_coordinates(sc, model, y_ref) if planar else None
    if sub is None:
        sub = np.arange(full)
    dim = len(sub)
    eye = np.eye(dim)
    E = np.zeros((dim, full))
    E[np.arange(dim), sub] = step

    def embed(z: np.ndarray) -> np.ndarray:
        x = np.zeros(full)
        x[sub] = z
        return x

    def forward(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The map at z and its forward-difference Jacobian, in one batch."""
        x = embed(z)
        mapped = flow.map(np.vstack([x, x + E]))[:, sub]
        return mapped[0], (mapped[1:] - mapped[0]).T / step

    z = np.zeros(dim) if x0 is None else np.asarray(x0, dtype=float)[sub].copy()
    mapped, J = forward(z)
    F = mapped - z
    residual = float(np.max(np.abs(F)))
    iterations = 0
    best, stalled = residual, 0
    bar = _ShootingProgress(2 * max_iter, progress)
    try:
        while residual > tol:
            iterations += 1
            bar.show(iterations, residual)
            if iterations > 2 * max_iter or stalled >= STALL:
                # no numbers in the message: a chart's failures group by their reason
                raise SimulationError("Newton shooting did not converge (the periodicity residual "
                                      "stopped falling); a resonance may leave no periodic "
                                      "solution near the vertical")
            dz = -np.linalg.solve(J - eye, F)
            # a trust region: steps of at most STEP_MAX (rad, or orbital rates), and a candidate
            # that leaves the neighbourhood of the vertical is no periodic libration about it
            # (and a fast tumble would cost a great many steps to integrate)
            longest = float(np.max(np.abs(dz)))
            if longest > STEP_MAX:
                dz *= STEP_MAX / longest
            z_new = z + dz
            if float(np.max(np.abs(z_new))) > REACH:
                raise SimulationError(
                    f"Newton shooting left the vertical (|x| > {REACH:g} rad or orbital rates); "
                    "a resonance may leave no periodic solution near it")
            x_new = embed(z_new)
            mapped_new = flow.map(x_new[None, :])[0, sub]
            F_new = mapped_new - z_new
            res_new = float(np.max(np.abs(F_new)))
            if res_new > 0.5 * residual and res_new > tol:
                J = (flow.map(x_new + E)[:, sub] - mapped_new).T / step
            else:  # Broyden: J dz reproduces the observed change of the map
                dg = mapped_new - mapped
                J = J + np.outer(dg - J @ dz, dz) / (dz @ dz)
            stalled = 0 if res_new < 0.9 * best else stalled + 1
            best = min(best, res_new)
            z, mapped, F, residual = z_new, mapped_new, F_new, res_new
    finally:
        bar.close()
    x = embed(z)
    if dim == full:
        mapped, J = flow.map_and_jacobian(x, central=True)
        residual = float(np.max(np.abs(mapped - x)))
        mult = np.linalg.eigvals(J)
    else:
        out = np.setdiff1d(np.arange(full), sub)
        Eo = np.zeros((len(out), full))
        Eo[np.arange(len(out)), out] = step
        mapped = flow.map(np.vstack([x, x + E, x - E, x + Eo]))
        residual = float(np.max(np.abs(mapped[0] - x)))
        J_in = (mapped[1:dim + 1, sub] - mapped[dim + 1:2 * dim + 1, sub]).T / (2.0 * step)
        J_out = mapped[2 * dim + 1:, out].T / step  # the map is zero out of plane at x
        mult = np.concatenate([np.linalg.eigvals(J_in), np.linalg.eigvals(J_out)])
    mult = mult[np.argsort(-np.abs(mult))]
    y0 = flow.states(x[None, :])[0]
    if peaks:
        y = flow.integrate(y0[None, :], np.linspace(0.0, flow.period, 201))[:, 0]
        peak = np.max(np.abs(np.degrees(rt.quat_to_euler321(flow.body_quaternions(y)))),
                      axis=0)
    else:
        peak = np.full((model.layout.n, 3), np.nan)
    return FloquetResult(sc, y0, mult, residual, max(iterations, 1), peak)


callable_module(__name__, floquet)
