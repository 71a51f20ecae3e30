"""Compile every numba kernel once and store it in the on-disk cache.

``python -m chainsat.fast.warmup`` (run by the Makefile's install step) moves the one-time
compilation (about 4 s on a 2-core box) out of the user's first call: afterwards a new process
loads the compiled code from disk and runs Table 1 for 10 orbits in well under a second.
"""

from __future__ import annotations

import time

import numpy as np

from ..model import Body, Hinge, Orbit, Spacecraft


def warmup() -> float:
    """Compile (or load from the cache) the integrators and the right-hand-side kernels
    (planar dense and recursive, the planar ensemble, three-dimensional, its complex-step
    variant).

    Returns
    -------
    float
        Seconds taken.
    """
    from . import FastModel, integrate, rhs

    start = time.perf_counter()
    bodies = (Body("a", 10.0, (1.0, 2.0, 2.5), l=(1.0, 0.0, 0.0)),
              Body("b", 1.0, (0.1, 0.2, 0.25), c=(0.5, 0.0, 0.0)))
    sc = Spacecraft(bodies, (Hinge(),), Orbit.from_rate(1e-3))
    arrays = sc.arrays
    y0 = np.array([0.01, 0.02, 0.0, 0.0])
    t = np.linspace(0.0, 10.0, 3)
    for formulation in ("dense", "recursive"):
        for quadratic in (True, False):
            integrate(arrays, y0, t, quadratic=quadratic, formulation=formulation)
        model = FastModel.from_arrays(arrays, formulation)
        rhs(model, model.create_data(), y0)
    # accelerations along a trajectory (post-processing of every planar run)
    from .kernels import accelerations_recursive

    rec = FastModel.from_arrays(arrays, "recursive")
    zeros = np.zeros((2, 2))
    accelerations_recursive(rec.props, rec.omega, rec.create_data().ws, np.vstack([y0, y0]),
                            zeros, zeros, True, np.empty((2, 2)))
    # the ensemble kernel of Monte Carlo response sweeps
    from .ensemble import Ensemble, integrate_many

    integrate_many(Ensemble.from_arrays([arrays], y0[None]), t)
    # the three-dimensional kernel, its compiled loop and the complex-step linearization
    from ..dynamics.spatial_linear import equilibrium, linear_matrices
    from ..dynamics.spatial_model import SpatialModel
    from ..simulation.spatial import OutputTimes, Solver, simulate_spatial

    sc3 = Spacecraft(bodies, (Hinge(kind="spherical"),), Orbit.from_rate(1e-3))
    simulate_spatial(sc3, OutputTimes(t=(10.0,)), Solver(backend="compiled"), progress=False)
    simulate_spatial(sc3, OutputTimes(t=(10.0,)), Solver(backend="scipy"), progress=False)
    # the eccentric-orbit loop (true anomaly as a state), also behind the Floquet analysis
    ecc = Spacecraft(bodies, (Hinge(kind="spherical"),),
                     Orbit("rate_rad_s", 1e-3, eccentricity=0.1))
    simulate_spatial(ecc, OutputTimes(t=(10.0,)), Solver(backend="compiled"), progress=False)
    spatial = SpatialModel.from_spacecraft(sc3)
    y_eq = equilibrium(spatial)[0]
    linear_matrices(spatial, y_eq)
    spatial.rhs(y_eq, spatial.create_data())  # the hot entry from Python
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"chainsat: compiled kernels ready ({warmup():.1f} s)")
