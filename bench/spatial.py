"""Three-dimensional rows of the benchmark: chains with spherical hinges.

1. One right-hand side of an n-body ball-jointed chain (free-floating B0, full inertia tensors,
   l and c off the body axes, every orbital term) from Python with preallocated data:
   ``SpatialModel.rhs(y, data)`` against Pinocchio's bare ``aba(model, data, q, v, tau)`` on
   the same tree (free flyer plus spherical joints); beside it the kernel alone in a compiled
   loop, so that the cost of the call from Python shows. Before a time is quoted the
   accelerations are compared at one random state with Pinocchio given the orbital loads
   (computed in Python) as external forces, by ``aba`` and by its dense route (``crba`` +
   ``rnea``).
2. Ten orbits of Table 1's chain with four spherical hinges (15 attitude degrees of freedom,
   18 with the mass centre's translation; physical full inertias), DOP853 rtol 1e-10 atol
   1e-12, 2001 outputs: chainsat's ``simulate_spatial`` against PyDy (Kane + Cython),
   Pinocchio and MuJoCo (loads from Python), final attitudes and rates compared with a tight
   reference before a time is quoted.

Times are medians of this process's CPU time (the wall time beside them), so that other
processes on a shared box do not enter the ratios. Run alone with
``python bench/run.py --spatial-only`` (a few minutes plus PyDy's build).
"""

from __future__ import annotations

import resource
import signal
import statistics
import time
from collections.abc import Callable
from contextlib import contextmanager

import common
import numpy as np
import spatial_problem as sp
from numba import njit
from scipy.integrate import solve_ivp

from chainsat import rotations as rt
from chainsat.dynamics import articulated as ab
from chainsat.dynamics.spatial_model import SpatialModel
from chainsat.simulation.spatial import OutputTimes, Solver, simulate_spatial

SIZES = (5, 50, 500, 5000)
#: the reference of the ten-orbit run (chainsat at tight tolerances)
TIGHT_RTOL, TIGHT_ATOL = 1e-13, 1e-15
#: Pinocchio 4's Data for this tree grows as nv^3 (its RSS grew by 228 MB at nv = 153 and
#: 1731 MB at nv = 303, i.e. ~8 doubles per nv^3); sizes that would need more than a quarter
#: of the free memory are not attempted (they would push the box into the OOM killer)
PIN_DATA_BYTES_PER_NV3 = 64
#: accelerations must agree with chainsat's to this, relative to their largest entry
AGREE_REL = 1e-9


def _fmt_t(s: float) -> str:
    if s >= 1.0:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.2f} ms"
    return f"{s * 1e6:.2f} us"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _available_memory() -> float:
    """MemAvailable in bytes (Linux), else 8 GiB."""
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    return 8.0 * 2**30


def _err(err: BaseException, width: int = 60) -> str:
    return f"{type(err).__name__}: {err}"[:width]


def median_cpu(fn: Callable[[], object], repeat: int, number: int = 1) -> tuple[float, float]:
    """Median CPU time of this process (s per call) over ``repeat`` rounds of ``number``
    calls, and the median wall time. CPU time is what is quoted: on a shared box the wall
    clock also counts the time other processes hold the cores."""
    cpu, wall = [], []
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(number):
            fn()
        cpu.append((time.process_time() - c0) / number)
        wall.append((time.perf_counter() - t0) / number)
    return statistics.median(cpu), statistics.median(wall)


def _cpu_with_children() -> float:
    """CPU time of this process and its finished children (a compiler run by PyDy), s."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime


@contextmanager
def _cpu_time_limit(seconds: float):
    """Raise TimeoutError in this (main) thread after ``seconds`` of its CPU time (a wall
    clock limit would also count the time other processes hold the cores)."""
    def handler(signum, frame):
        raise TimeoutError(f"did not finish within {seconds:.0f} s of CPU time")

    old = signal.signal(signal.SIGPROF, handler)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, old)


@njit  # not cached: numba's cache would not see a change of the kernel's file
def _kernel_loop(ints, props, omega, y, bt, ht, ws, IA, tmp, out, reps):
    """``reps`` calls of the kernel from compiled code: its cost without the call from
    Python."""
    for _ in range(reps):
        ab.rhs(ints, props, omega, y, bt, ht, ws, IA, tmp, out)


def _peer_accelerations(model: SpatialModel, kin: dict, a: np.ndarray) -> np.ndarray:
    """A peer's inertial-frame accelerations [B0 linear, B0 angular, joints] in chainsat's
    speeds' derivatives: B0's rate relative to F_t differs from the inertial one by the
    frame's rotation, d/dt w0 = a_ang - C0^T (Omega t3 x w0)."""
    C0 = kin["C"][0]
    dw0 = a[3:6] - C0.T @ np.cross(model.omega * rt.E3, kin["w"][0])
    return np.r_[dw0, a[6:]]


def bench_rhs(quick: bool) -> tuple[str, dict]:
    try:
        import pinocchio as pin
        from peers import pinocchio_spatial as pps
    except ImportError as err:
        pin = None
        missing = _err(err)
    rows, checks, per_body = [], [], {}
    for n in SIZES:
        sc = sp.spherical_boom(n)
        model = SpatialModel.from_spacecraft(sc)
        d = model.create_data()
        y = sp.random_state(model)
        model.rhs(y, d)
        number = max(1, 50000 // n)
        reps = 5 if quick else 9
        t_c, _ = median_cpu(lambda model=model, y=y, d=d: model.rhs(y, d), reps, number)
        per_body[n] = t_c / n
        k = model.create_data()
        args = (model.ints, model.props, model.omega, y, k.body_torque, k.hinge_torque, k.ws,
                k.IA, k.tmp, k.out)
        _kernel_loop(*args, 1)
        t_k = median_cpu(lambda args=args, r=number: _kernel_loop(*args, r), reps)[0] / number
        cells = [str(n), str(model.layout.nv), _fmt_t(t_c), f"{t_c / n * 1e9:.0f} ns",
                 _fmt_t(t_k)]
        ref = d.out[model.layout.nq:].copy()
        scale = float(np.max(np.abs(ref)))
        if pin is None:
            cells += [f"not installed: {missing}"] * 2
            rows.append(cells)
            continue
        need = PIN_DATA_BYTES_PER_NV3 * model.layout.nv**3
        if need > 0.25 * _available_memory():
            note = (f"not run: Pinocchio's Data would need ~{need / 2**30:.0f} GiB "
                    f"({PIN_DATA_BYTES_PER_NV3} nv^3 bytes)")
            checks.append([str(n), note, "-"])
            cells += [note, "-"]
            rows.append(cells)
            continue
        try:
            kin = sp.kinematics(model, y)
            x = pps.from_chainsat(sc, y, kin, model.omega)
            ch = pps.Chain(sc)
            q, v = ch.normalized(x[:ch.nq]), x[ch.nq:]
            dev_aba = np.max(np.abs(_peer_accelerations(model, kin, ch.accelerations(
                0.0, q, v)) - ref)) / scale
            if n <= 500:
                M = pin.crba(ch.model, ch.data, q)
                M = np.triu(M) + np.triu(M, 1).T
                b = pin.rnea(ch.model, ch.data, q, v, ch.tau, ch.fext)
                a_dense = np.linalg.solve(M, -b)
                dev_dense = np.max(np.abs(_peer_accelerations(model, kin, a_dense) - ref)) / scale
                dense = f"{dev_dense:.1e}"
            else:
                dense = "not run (dense nv x nv)"
            checks.append([str(n), f"{dev_aba:.1e}", dense])
            for forces in (False, True):
                g = pps.bare_aba(ch, x, forces)
                g()
                t_p, _ = median_cpu(g, reps, number)
                cells.append(f"{_fmt_t(t_p)} ({t_p / t_c:.1f}x)")
        except Exception as err:
            checks.append([str(n), f"fails here: {_err(err)}", "-"])
            cells += [f"fails here: {_err(err, 45)}", "-"]
        rows.append(cells)
    flat = per_body[SIZES[-1]] / per_body[50]
    text = _table(["bodies", "dof", "chainsat SpatialModel.rhs(y, data) (all terms, from "
                   "Python), median CPU time per call", "per body",
                   "the same kernel alone, in a compiled loop",
                   "Pinocchio bare aba, no external forces (ratio to chainsat)",
                   "Pinocchio aba with a fixed set of external forces (ratio)"], rows)
    text += (f"\n\nPer-body cost at {SIZES[-1]} bodies / at 50 bodies: {flat:.2f} (linear in N "
             "means flat).\n\nAgreement at one random state (rotations ~0.1 rad, rates ~1e-3 "
             "rad/s), Pinocchio given the orbital loads as external forces; largest "
             "difference from chainsat's accelerations, relative to their largest entry:\n\n")
    text += _table(["bodies", "Pinocchio aba", "Pinocchio crba + rnea, dense solve"], checks)
    return text, {"flat": flat, "checks": checks}


def _agree(ref: tuple[np.ndarray, np.ndarray], got: tuple[np.ndarray, np.ndarray],
           omega: float) -> float:
    """Largest difference of final attitudes (matrix entries, ~rad) and rates (per orbital
    rate)."""
    return max(float(np.max(np.abs(got[0] - ref[0]))),
               float(np.max(np.abs(got[1] - ref[1]))) / omega)


def bench_run(quick: bool, pydy_timeout: float) -> tuple[str, dict]:
    sc = sp.table1_spherical()
    model = SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y0 = sp.table1_initial(sc)
    times = OutputTimes(common.ORBITS, common.SAMPLES_PER_ORBIT)
    solver = Solver(rtol=common.RTOL, atol=common.ATOL, backend="scipy")
    compiled = Solver(rtol=common.RTOL, atol=common.ATOL, backend="compiled")
    t_eval = times.grid(sc)
    w = model.omega

    def run_chainsat():
        return simulate_spatial(sc, times, solver, y0=y0, progress=False)

    res = run_chainsat()
    assert res.status == "complete", res.message
    reps = 3 if quick else 5
    warm, warm_wall = median_cpu(run_chainsat, reps)
    ref = sp.body_states(model, res.y[-1])
    # This chain's motion is large, so rtol 1e-10 leaves a global error far above the planar
    # bench's 1e-7 agreement limit: every tool is judged against a tight reference instead
    # and quoted if it is within 10x chainsat's own error (or 1e-7).
    tight = simulate_spatial(sc, times, Solver(rtol=TIGHT_RTOL, atol=TIGHT_ATOL), y0=y0,
                             progress=False)
    ref_tight = sp.body_states(model, tight.y[-1])
    own = _agree(ref_tight, ref, w)
    limit = max(common.AGREE_RAD, 10.0 * own)
    max_angle = max(float(np.degrees(np.arccos(np.clip((np.trace(C) - 1.0) / 2.0, -1.0, 1.0))))
                    for C in ref_tight[0])
    # the same right-hand side in a bare solve_ivp, to separate the solver's share
    d = model.create_data()
    bt, ht = np.zeros((lay.n, 3)), np.zeros(lay.nv - 3)
    atol = np.full(lay.size, common.ATOL)
    atol[lay.nq:] *= w
    calls = [0]

    def f(_t, y):
        calls[0] += 1
        ab.rhs(model.ints, model.props, w, y, bt, ht, d.ws, d.IA, d.tmp, d.out)
        return d.out.copy()

    def run_bare():
        return solve_ivp(f, (0.0, t_eval[-1]), y0, method="DOP853", rtol=common.RTOL,
                         atol=atol, t_eval=t_eval)

    calls[0] = 0
    sol = run_bare()
    n_calls = calls[0]
    t_bare, bare_wall = median_cpu(run_bare, reps)
    t_f, _ = median_cpu(lambda: f(0.0, y0), 5, 2000)
    res_c = simulate_spatial(sc, times, compiled, y0=y0, progress=False)
    t_comp, comp_wall = median_cpu(lambda: simulate_spatial(sc, times, compiled, y0=y0,
                                                            progress=False), reps)
    fin_c = sp.body_states(model, res_c.y[-1])
    rows = [["chainsat simulate_spatial, backend='scipy' (scipy DOP853 over the compiled O(N) "
             "rhs, warm)", _fmt_t(warm), _fmt_t(warm_wall), "1", f"reference / {own:.1e}",
             str(len(res.t))],
            [f"  the same rhs in a bare solve_ivp: {n_calls} calls at {_fmt_t(t_f)} each, "
             f"so {_fmt_t(n_calls * t_f)} in the rhs and the rest in scipy's Python stepping",
             _fmt_t(t_bare), _fmt_t(bare_wall), f"{t_bare / warm:.2f}x",
             f"{_agree(ref, sp.body_states(model, sol.y[:, -1]), w):.1e} / "
             f"{_agree(ref_tight, sp.body_states(model, sol.y[:, -1]), w):.1e}",
             str(sol.y.shape[1])],
            ["chainsat simulate_spatial, backend='compiled' (the default: numba DOP853 loop, "
             "warm)", _fmt_t(t_comp), _fmt_t(comp_wall), f"{t_comp / warm:.2f}x",
             f"{_agree(ref, fin_c, w):.1e} / {_agree(ref_tight, fin_c, w):.1e}",
             str(len(res_c.t))]]
    results = {"chainsat_warm": warm, "rhs_calls": n_calls, "rhs_s": t_f}
    C0, _ = sp.body_states(model, y0)

    def peer_row(name: str, run, states, repeat: int, extra: str = "") -> None:
        try:
            sol = run()
        except Exception as err:
            rows.append([name, f"failed to run here: {_err(err, 80)}", "-", "-", "-", "-"])
            return
        final = states(sol.t[-1], sol.y[:, -1])
        dev, dev_t = _agree(ref, final, w), _agree(ref_tight, final, w)
        if dev_t > limit or not sol.success or sol.y.shape[1] != len(t_eval):
            rows.append([name, f"NOT QUOTED: final state differs from the reference by "
                         f"{dev_t:.2e}", "-", "-", "-", str(sol.y.shape[1])])
            return
        t, t_wall = median_cpu(run, repeat)
        results[name] = t
        rows.append([name + extra, _fmt_t(t), _fmt_t(t_wall), f"{t / warm:.1f}x",
                     f"{dev:.1e} / {dev_t:.1e}", str(sol.y.shape[1])])

    def ivp(fun, x0, atol_x):
        return lambda: solve_ivp(fun, (0.0, t_eval[-1]), x0, method="DOP853",
                                 rtol=common.RTOL, atol=atol_x, t_eval=t_eval)

    try:
        from peers import pydy_spatial

        try:
            c0 = _cpu_with_children()
            with _cpu_time_limit(pydy_timeout):
                fp, states_p, build_s = pydy_spatial.build(sc, "cython")
            build_cpu = _cpu_with_children() - c0
            results["pydy_build"] = (build_cpu, build_s)
            x0 = pydy_spatial.initial_state(C0, y0[lay.nq:])
            atol_p = np.full(x0.size, common.ATOL)
            atol_p[x0.size // 2:] *= w
            peer_row("PyDy Kane + cython", ivp(fp, x0, atol_p),
                     lambda _t, x: states_p(x), 3 if quick else 5,
                     f" (derivation + code generation once: {_fmt_t(build_cpu)} CPU, "
                     f"{_fmt_t(build_s)} wall)")
        except Exception as err:
            rows.append(["PyDy Kane + cython", f"failed here: {_err(err, 80)}", "-", "-", "-",
                         "-"])
    except ImportError as err:
        rows.append(["PyDy", f"not installed: {_err(err)}", "-", "-", "-", "-"])
    kin = sp.kinematics(model, y0)
    try:
        from peers import pinocchio_spatial as pps

        ch = pps.Chain(sc)
        x0 = pps.from_chainsat(sc, y0, kin, w)
        atol_x = np.full(x0.size, common.ATOL)
        atol_x[ch.nq:] *= w
        peer_row("Pinocchio aba + loads from Python", ivp(ch.rhs, x0, atol_x), ch.body_states,
                 1 if quick else 3)
    except ImportError as err:
        rows.append(["Pinocchio", f"not installed: {_err(err)}", "-", "-", "-", "-"])
    try:
        from peers import mujoco_spatial as mjs

        chm = mjs.Chain(sc)
        x0 = chm.from_chainsat(y0, kin, lay)
        atol_x = np.full(x0.size, common.ATOL)
        atol_x[chm.nq:] *= w
        peer_row("MuJoCo mj_forward + loads from Python", ivp(chm.rhs, x0, atol_x),
                 chm.body_states, 1 if quick else 3)
    except ImportError as err:
        rows.append(["MuJoCo", f"not installed: {_err(err)}", "-", "-", "-", "-"])
    text = _table([f"tool (Table 1 masses and lengths, 4 spherical hinges: {lay.nv} attitude "
                   f"dof, {lay.nv + 3} with the mass centre's translation; "
                   "10 orbits, DOP853 rtol 1e-10 atol 1e-12)", "median CPU time",
                   "median wall time", "CPU time / chainsat",
                   f"final-state deviation from chainsat / from the rtol {TIGHT_RTOL:g} "
                   "reference", "outputs"], rows)
    text += ("\n\nChain: Table 1's masses, lengths and orbit; principal moments I22, I33 of "
             "Table 1 with I11 raised by I33 - I22 (Table 1's break the triangle inequality), "
             f"axes tilted {sp.TILT_DEG:g} deg about (1, 1, 1)/sqrt 3, so every inertia "
             "tensor is full; B0 and each hinge turned 2.5 deg in pitch and 1 deg in roll "
             "and yaw, at rest. The motion is large (the bodies end up to "
             f"{max_angle:.0f} deg from F_t), so rtol 1e-10 leaves a global error of "
             f"{own:.1e} (chainsat against itself at rtol {TIGHT_RTOL:g}); a tool is quoted "
             f"if its final state is within {limit:.1e} of that reference (10x chainsat's own "
             "error, or 1e-7). Final-state deviation: largest difference of the final attitude "
             "matrices and of the rates relative to F_t (per orbital rate). chainsat and "
             "PyDy integrate the 15 attitude dof (the composite mass centre stays on the orbit "
             "by construction); Pinocchio and MuJoCo also integrate the free flyer's "
             "translation in the falling frame.")
    return text, results


def run(quick: bool, pydy_timeout: float = 600.0) -> list[tuple[str, str]]:
    """The three-dimensional sections as (title, markdown) pairs."""
    out = []
    for title, fn in (("Three dimensions: one right-hand side, spherical hinges",
                       lambda: bench_rhs(quick)),
                      ("Three dimensions: five-body spherical chain, 10 orbits",
                       lambda: bench_run(quick, pydy_timeout))):
        t0 = time.perf_counter()
        text, _ = fn()
        out.append((title, text))
        print(f"### {title} ({time.perf_counter() - t0:.0f} s)\n\n{text}\n", flush=True)
    return out
