"""Benchmark chainsat against its peers, side by side in one process (``make bench``).

Same chain (Table 1), same tolerance (DOP853, rtol 1e-10, atol 1e-12), same 2001 outputs for
every tool, and the final states checked against chainsat's before any time is quoted. Peers
are optional (``pip install -e ".[test,bench]"``); one that cannot be imported or run is
reported as such and the others go on. Medians over repeats (the box is small and noisy).
Writes the tables to stdout and into bench/README.md between the markers (the
three-dimensional rows of ``bench/spatial.py`` between their own; ``--spatial-only`` runs just
those).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import textwrap
import time
import tracemalloc
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from chainsat import batch, fast  # noqa: E402
from chainsat.dynamics import exact  # noqa: E402

MARK_START = "<!-- bench:start -->"
MARK_END = "<!-- bench:end -->"
MARK3_START = "<!-- bench3d:start -->"
MARK3_END = "<!-- bench3d:end -->"
MARKF_START = "<!-- benchfloquet:start -->"
MARKF_END = "<!-- benchfloquet:end -->"


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        mem = int(Path("/proc/meminfo").read_text().split()[1]) / 2**20
        mem_s = f"{mem:.0f} GiB RAM"
    except (OSError, ValueError, IndexError):
        mem_s = "RAM unknown"
    import numba
    import scipy

    versions = [f"Python {platform.python_version()}", f"numpy {np.__version__}",
                f"scipy {scipy.__version__}", f"numba {numba.__version__}"]
    for mod, name in (("pydy", "pydy"), ("Cython", "cython"), ("pinocchio", "pin"),
                      ("mujoco", "mujoco"), ("sympy", "sympy")):
        try:
            versions.append(f"{name} {__import__(mod).__version__}")
        except Exception:
            versions.append(f"{name} not installed")
    return (f"{cpu}, {os.cpu_count()} cores, {mem_s}, {platform.system()} "
            f"{platform.release()}; " + ", ".join(versions))


def fmt_t(s: float) -> str:
    if s >= 1.0:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.2f} ms"
    return f"{s * 1e6:.2f} us"


def table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def agree(y_ref: np.ndarray, y: np.ndarray, n: int, omega: float) -> tuple[bool, float]:
    """Final absolute angles (rad) and rates (as dtheta/d(orbit angle)) agree with chainsat."""
    d = max(float(np.max(np.abs(y[:n] - y_ref[:n]))),
            float(np.max(np.abs(y[n:] - y_ref[n:]))) / omega)
    return d < common.AGREE_RAD, d


def cold_call(fresh_cache: bool) -> float:
    """Wall time of a new process importing chainsat.fast and integrating Table 1 once."""
    code = textwrap.dedent(f"""
        import time
        t0 = time.perf_counter()
        import sys
        sys.path.insert(0, {str(HERE)!r})
        import common
        from chainsat import fast
        p = common.table1()
        y, status, msg = fast.integrate(p.arrays, p.y0, p.t_eval, common.RTOL, common.ATOL,
                                        True, None, None)
        assert status == 0, msg
        print(time.perf_counter() - t0)
    """)
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        if fresh_cache:
            env["NUMBA_CACHE_DIR"] = tmp
        out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                             capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def bench_table1(quick: bool) -> tuple[str, dict]:
    p = common.table1()
    n = p.arrays.n
    reps = 3 if quick else 7
    y_ref, status, msg = fast.integrate(p.arrays, p.y0, p.t_eval, common.RTOL, common.ATOL,
                                        True, None, None)
    assert status == 0, msg
    warm, _ = common.median_time(lambda: fast.integrate(
        p.arrays, p.y0, p.t_eval, common.RTOL, common.ATOL, True, None, None), reps)
    final = y_ref[-1]
    rows = []
    results = {"chainsat_warm": warm}
    rows.append(["chainsat.fast.integrate (numba DOP853, warm)", fmt_t(warm), "1", "reference",
                 f"{len(p.t_eval)}"])
    cold = cold_call(False)
    first = cold_call(True)
    results.update(cold=cold, first=first)
    rows.append(["chainsat cold process, compiled code cached on disk (import + load + run)",
                 fmt_t(cold), "-", "-", f"{len(p.t_eval)}"])
    rows.append(["chainsat first ever call (compiles and writes the disk cache)", fmt_t(first),
                 "-", "-", f"{len(p.t_eval)}"])

    def peer_row(name: str, run, to_abs, repeat: int, extra: str = "") -> None:
        try:
            sol = run()
        except Exception as err:
            rows.append([name, f"failed to run here: {type(err).__name__}: {err}"[:90], "-",
                         "-", "-"])
            return
        ok, dev = agree(final, to_abs(sol.y[:, -1]), n, p.arrays.omega)
        if not ok or not sol.success or sol.y.shape[1] != len(p.t_eval):
            rows.append([name, f"NOT QUOTED: final state differs by {dev:.2e}", "-", "-",
                         str(sol.y.shape[1])])
            return
        t, _ = common.median_time(run, repeat)
        results[name] = t
        rows.append([name + extra, fmt_t(t), f"{t / warm:.0f}x", f"{dev:.1e}",
                     str(sol.y.shape[1])])

    def ivp(f, x0):
        return lambda: solve_ivp(f, (0.0, p.t_eval[-1]), x0, method="DOP853", rtol=common.RTOL,
                                 atol=common.ATOL, t_eval=p.t_eval)

    ident = lambda y: y  # noqa: E731
    model = exact.PlanarModel.from_arrays(p.arrays)

    def f_scipy(_t, y):
        return np.r_[y[n:], exact.accelerations(model, y[:n], y[n:], np.zeros(n))]

    peer_row("scipy solve_ivp on chainsat's O(N^2) exact.accelerations", ivp(f_scipy, p.y0),
             ident, 3)
    try:
        from peers import pydy_kane

        for gen, repeat in (("cython", 3 if quick else 5), ("lambdify", 3)):
            try:
                f, build_s = pydy_kane.build(p.arrays, gen)
            except Exception as err:
                rows.append([f"PyDy Kane + {gen}", f"failed here: {type(err).__name__}: {err}"
                             [:90], "-", "-", "-"])
                continue
            results[f"pydy_{gen}_build"] = build_s
            peer_row(f"PyDy Kane + {gen}", ivp(f, p.y0), ident, repeat,
                     f" (derivation + code generation {fmt_t(build_s)} once)")
    except ImportError as err:
        rows.append(["PyDy", f"not installed: {err}", "-", "-", "-"])
    try:
        from peers import pinocchio_chain as pc

        x0 = pc.initial_state(p.arrays, p.y0)
        peer_row("Pinocchio aba + loads from Python", ivp(pc.make_rhs(p.arrays), x0),
                 lambda x: pc.to_absolute(p.arrays, x), 1 if quick else 3)
    except ImportError as err:
        rows.append(["Pinocchio", f"not installed: {err}", "-", "-", "-"])
    try:
        from peers import mujoco_chain as mc
        from peers import pinocchio_chain as pc

        x0 = pc.initial_state(p.arrays, p.y0)
        peer_row("MuJoCo mj_forward + loads from Python", ivp(mc.make_rhs(p.arrays), x0),
                 lambda x: pc.to_absolute(p.arrays, x), 1 if quick else 3)
    except ImportError as err:
        rows.append(["MuJoCo", f"not installed: {err}", "-", "-", "-"])
    text = table(["tool (Table 1, 10 orbits, DOP853 rtol 1e-10 atol 1e-12)", "median time",
                  "time / chainsat", "final-state deviation (rad)", "outputs"], rows)
    return text, results


def bench_rhs(quick: bool) -> tuple[str, dict]:
    sizes = (5, 50, 500, 5000)
    rows = []
    per_body = {}
    try:
        from peers import pinocchio_chain as pc
    except ImportError:
        pc = None
    try:
        from peers import mujoco_chain as mc
    except ImportError:
        mc = None
    for n in sizes:
        arrays = common.boom(n)
        m = fast.FastModel.from_arrays(arrays, "recursive")
        d = m.create_data()
        rng = np.random.default_rng(0)
        y = np.r_[rng.normal(scale=0.1, size=n), rng.normal(scale=1e-3, size=n)]
        out = np.empty(2 * n)
        fast.rhs(m, d, y, out)
        number = max(1, 100000 // n)
        t_c, _ = common.median_time(lambda m=m, d=d, y=y, out=out: fast.rhs(m, d, y, out),
                                    5, number)
        per_body[n] = t_c / n
        cells = [str(n), fmt_t(t_c), f"{t_c / n * 1e9:.0f} ns"]
        for peer, maker in ((pc, "bare_aba"), (mc, "bare_forward")):
            if peer is None:
                cells.append("not installed")
                continue
            try:
                g = getattr(peer, maker)(n)
                g()
                t_p, _ = common.median_time(g, 5, max(1, number // 4))
                cells.append(f"{fmt_t(t_p)} ({t_p / t_c:.1f}x)")
            except Exception as err:
                cells.append(f"fails here: {type(err).__name__}: {str(err)[:50]}")
        rows.append(cells)
    flat = per_body[5000] / per_body[50]
    text = table(["bodies", "chainsat.fast.rhs (all terms, from Python)", "per body",
                  "Pinocchio bare aba (ratio to chainsat)",
                  "MuJoCo bare mj_forward (ratio to chainsat)"], rows)
    text += (f"\n\nPer-body cost at 5000 bodies / at 50 bodies: {flat:.2f} "
             "(linear in N means flat; target within 2x).")
    return text, {"flat": flat}


def bench_batch(quick: bool) -> tuple[str, dict]:
    from scipy.linalg import eigh

    import chainsat

    sc = chainsat.load(common.TABLE1)
    B = 100_000
    rng = np.random.default_rng(1)
    b = batch.BatchArrays.repeat(sc.arrays, B)
    b.m[:] *= rng.uniform(0.5, 1.5, b.m.shape)
    b.l[..., 0] *= rng.uniform(0.5, 1.5, b.m.shape)
    b.Ip[..., 0, 0] *= rng.uniform(0.5, 1.5, b.m.shape)
    t, res = common.median_time(lambda: batch.modes(b), 3)
    k = 2000
    M, K = batch.matrices(b.take(slice(0, k)))
    t_loop, ref = common.median_time(lambda: [eigh(K[i], M[i], eigvals_only=True)
                                              for i in range(k)], 3)
    dev = float(np.max(np.abs(np.array(ref) / sc.orbit.rate**2 - res.eigenvalues[:k])))
    t_loop *= B / k
    rows = [["chainsat.batch.modes (batched Cholesky + eigvalsh)", fmt_t(t), "1"],
            [f"Python loop of scipy.linalg.eigh(K, M) (timed on {k}, scaled)", fmt_t(t_loop),
             f"{t_loop / t:.0f}x"]]
    text = table([f"modal analysis of {B} random five-body chains", "median time",
                  "time / chainsat"], rows)
    text += f"\n\nLargest eigenvalue difference between the two: {dev:.1e} (omega^2/Omega^2)."
    return text, {"batch": t}


def bench_memory() -> tuple[str, dict]:
    n = 5000
    arrays = common.boom(n)
    m = fast.FastModel.from_arrays(arrays, "recursive")
    d = m.create_data()
    y = np.r_[np.linspace(0.0, 0.1, n), np.full(n, 1e-4)]
    out = np.empty(2 * n)
    fast.rhs(m, d, y, out)
    tracemalloc.start()
    before, _ = tracemalloc.get_traced_memory()
    tracemalloc.reset_peak()
    for _ in range(100):
        fast.rhs(m, d, y, out)
    after, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    grown = max(after - before, peak - before)  # any array made in a call would show here
    # a 10-orbit result of a 500-body chain (2001 outputs), natural response from 2.5 deg
    n5 = 500
    a5 = common.boom(n5)
    period = 2 * np.pi / a5.omega
    t_eval = np.linspace(0.0, 10 * period, 2001)
    y0 = np.r_[np.full(n5, np.radians(2.5)) * np.linspace(1, 0, n5), np.zeros(n5)]
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    t0 = time.perf_counter()
    y5, status, _ = fast.integrate(a5, y0, t_eval, common.RTOL, common.ATOL, True, None, None)
    t5 = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rows = [["5000-body right-hand side: Python-side memory held during 100 calls (tracemalloc; "
             "one state-sized array would be 80 kB; the compiled body's lack of heap "
             "allocation is checked on its LLVM code by tests/fast/test_memory.py)", f"{grown} B"],
            ["5000-body model + data (workspace) size",
             f"{(m.props.nbytes + d.ws.nbytes + d.out.nbytes) / 2**20:.2f} MiB"],
            [f"500-body chain, 10 orbits, {len(t_eval)} outputs: result size",
             f"{y5.nbytes / 2**20:.1f} MiB"],
            ["  peak traced memory during the run / growth of max RSS",
             f"{peak / 2**20:.1f} MiB / {(rss1 - rss0) / 1024:.1f} MiB"],
            ["  wall time (status " + str(status) + ")", fmt_t(t5)]]
    return table(["memory", "value"], rows), {"alloc": grown}


def bench_boom() -> tuple[str, dict]:
    try:
        from chainsat.fast.sparse_modes import lowest_modes
    except ImportError as err:
        return f"(sparse modes not available: {err})", {}
    rows = []
    for n in (5000, 50000):
        arrays = common.boom(n, springs=True)
        t, res = common.median_time(lambda arrays=arrays: lowest_modes(arrays, k=4), 3)
        rows.append([str(n), fmt_t(t), ", ".join(f"{x:.5f}" for x in res.cycles_per_orbit),
                     f"{8 * (n * n) * 2 / 2**30:.1f} GiB"])
    return table(["boom bodies", "lowest 4 modes (sparse, shift-invert eigsh)",
                  "cycles per orbit", "dense M and K would need"], rows), {}


def write_section(body: str, start: str, end: str, report: str) -> str:
    """``body`` with the text between the markers ``start`` and ``end`` replaced by
    ``report`` (the markers are appended if missing)."""
    if start not in body or end not in body:
        body = body.rstrip("\n") + f"\n\n{start}\n{end}\n"
    head, rest = body.split(start, 1)
    _, tail = rest.split(end, 1)
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    return f"{head}{start}\nLatest run: {stamp}.\n\n{report}\n{end}{tail}"


def load_average() -> str:
    try:
        one, five, _ = os.getloadavg()
    except OSError:
        return "load average unknown"
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) at the start"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--no-write", action="store_true", help="do not update bench/README.md")
    ap.add_argument("--spatial-only", action="store_true",
                    help="run only the three-dimensional rows (bench/spatial.py)")
    ap.add_argument("--floquet-only", action="store_true",
                    help="run only the Floquet rows (bench/floquet.py)")
    ap.add_argument("--pydy-timeout", type=float, default=600.0, metavar="SECONDS",
                    help="give up PyDy's three-dimensional derivation after this much CPU "
                    "time (default 600)")
    args = ap.parse_args()
    readme = HERE / "README.md"
    import spatial

    def spatial_report() -> str:
        print("running: three-dimensional rows ...", file=sys.stderr, flush=True)
        head = f"Machine: {machine()}; {load_average()}."
        sections = spatial.run(args.quick, args.pydy_timeout)
        return "\n".join([head, ""] + [f"### {t}\n\n{x}\n" for t, x in sections])

    def floquet_report() -> str:
        import floquet

        print("running: Floquet rows ...", file=sys.stderr, flush=True)
        head = f"Machine: {machine()}; {load_average()}."
        sections = floquet.run(args.quick)
        return "\n".join([head, ""] + [f"### {t}\n\n{x}\n" for t, x in sections])

    if args.floquet_only:
        reportf = floquet_report()
        if not args.no_write:
            body = readme.read_text() if readme.exists() else ""
            readme.write_text(write_section(body, MARKF_START, MARKF_END, reportf))
        return 0
    if args.spatial_only:
        report3 = spatial_report()
        if not args.no_write:
            body = readme.read_text() if readme.exists() else ""
            readme.write_text(write_section(body, MARK3_START, MARK3_END, report3))
        return 0
    parts = [f"Machine: {machine()}", ""]
    for title, fn in (("Table 1, 10 orbits", lambda: bench_table1(args.quick)),
                      ("One right-hand-side evaluation", lambda: bench_rhs(args.quick)),
                      ("Batched modal analysis", lambda: bench_batch(args.quick)),
                      ("Memory", bench_memory),
                      ("Long boom: lowest modes without a dense eigenproblem", bench_boom)):
        print(f"running: {title} ...", file=sys.stderr, flush=True)
        text, _ = fn()
        parts += [f"### {title}", "", text, ""]
        print(f"### {title}\n\n{text}\n", flush=True)
    report = "\n".join(parts)
    report3 = spatial_report()
    reportf = floquet_report()
    if not args.no_write:
        body = readme.read_text() if readme.exists() else ""
        body = write_section(body, MARK_START, MARK_END, report)
        body = write_section(body, MARK3_START, MARK3_END, report3)
        readme.write_text(write_section(body, MARKF_START, MARKF_END, reportf))
    return 0


if __name__ == "__main__":
    sys.exit(main())
