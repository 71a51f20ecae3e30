"""The right-hand side allocates nothing per call (preallocated model/data split)."""

from __future__ import annotations

import tracemalloc

import numba
import numpy as np

from chainsat.fast import FastModel, kernels, rhs
from chainsat.model import ChainArrays


def _boom(n: int) -> ChainArrays:
    Ip = np.tile(np.diag([0.1, 2.0]), (n, 1, 1))
    l = np.tile([1.0, 0.05], (n, 1))
    c = np.tile([0.5, 0.0], (n, 1))
    c[0] = 0.0
    return ChainArrays(m=np.full(n, 2.0), I33=np.full(n, 2.1), Ip=Ip, l=l, c=c,
                       k=np.r_[0.0, np.full(n - 1, 1.0)], d=np.r_[0.0, np.full(n - 1, 0.1)],
                       omega=1.1e-3)


def test_compiled_kernel_has_no_heap_allocation() -> None:
    """The generated code calls no allocator (an uncached copy, since cached code hides IR)."""
    fresh = numba.njit(kernels.rhs_recursive.py_func)
    model = FastModel.from_arrays(_boom(8), "recursive")
    data = model.create_data()
    fresh(model.props, model.omega, data.ws, np.zeros(16), data.body_torque, data.hinge_torque,
          True, data.out)
    (ir,) = fresh.inspect_llvm().values()
    assert "define" in ir
    assert "NRT_MemInfo_alloc" not in ir and "NRT_Allocate" not in ir


def test_5000_body_rhs_allocates_nothing_per_call() -> None:
    n = 5000
    model = FastModel.from_arrays(_boom(n), "recursive")
    data = model.create_data()
    y = np.r_[np.linspace(0, 0.1, n), np.full(n, 1e-4)]
    out = np.empty(2 * n)
    rhs(model, data, y, out)
    first = out.copy()
    tracemalloc.start()
    try:
        before = tracemalloc.take_snapshot()
        for _ in range(20):
            rhs(model, data, y, out)
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename") if s.size_diff > 0)
    assert grown < 1024  # bytes: snapshot bookkeeping only, no arrays (one would be 80 kB)
    np.testing.assert_array_equal(out, first)  # workspace is reset between calls
