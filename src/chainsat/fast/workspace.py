"""Model/data split of the compiled kernels (as in Pinocchio): constant model, scratch data.

:class:`FastModel` holds the packed chain (read-only, shareable between threads and
processes); :class:`FastData` holds every buffer one evaluation writes, so repeated calls of
:func:`rhs` allocate nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dynamics import exact
from ..errors import ModelError
from ..model import ChainArrays
from . import kernels

#: Chains up to this many bodies use the dense coefficient kernel under ``"auto"`` (measured
#: crossover on the bench box; see docs/performance.md).
DENSE_MAX_BODIES = 3

FORMULATIONS = ("auto", "recursive", "dense")


def pack(arrays: ChainArrays) -> np.ndarray:
    """The (n, NPROP) packed property table the kernels read (columns in :mod:`.kernels`)."""
    props = np.column_stack([
        arrays.m, arrays.I33, arrays.Ip[:, 0, 0], arrays.Ip[:, 0, 1], arrays.Ip[:, 1, 1],
        arrays.l[:, 0], arrays.l[:, 1], arrays.c[:, 0], arrays.c[:, 1], arrays.k, arrays.d,
    ]).astype(np.float64)
    return np.ascontiguousarray(props)


def resolve_formulation(formulation: str, n: int) -> str:
    """``"auto"`` -> ``"dense"`` for n <= DENSE_MAX_BODIES, else ``"recursive"``."""
    if formulation not in FORMULATIONS:
        raise ModelError("formulation", formulation, f"must be one of {', '.join(FORMULATIONS)}")
    if formulation == "auto":
        return "dense" if n <= DENSE_MAX_BODIES else "recursive"
    return formulation


@dataclass(frozen=True)
class FastModel:
    """Constant part of a chain for the compiled kernels.

    Attributes
    ----------
    props : (n, NPROP) read-only packed properties.
    omega : orbital rate, rad/s.
    formulation : ``"recursive"`` (O(N) articulated-body) or ``"dense"`` (O(N^2) coefficients).
    a, b, W : the dense formulation's constant coefficients (empty placeholders if unused).
    """

    props: np.ndarray
    omega: float
    formulation: str
    a: np.ndarray = field(repr=False)
    b: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)

    @classmethod
    def from_arrays(cls, arrays: ChainArrays, formulation: str = "auto") -> FastModel:
        """Pack a chain; ``formulation`` is ``"auto"``, ``"recursive"`` or ``"dense"``."""
        form = resolve_formulation(formulation, arrays.n)
        props = pack(arrays)
        if form == "dense":
            pm = exact.PlanarModel.from_arrays(arrays)
            a = np.ascontiguousarray(pm.a)
            b = np.ascontiguousarray(pm.b)
            W = np.ascontiguousarray(pm.W)
        else:
            a = np.zeros((1, 1))
            b = np.zeros((1, 1))
            W = np.zeros((1, 1, 2, 2))
        # left writable: the ensemble kernel slices writable stacks, and a read-only flag
        # here would compile a second copy of the whole DOP853 loop for this route
        return cls(props, float(arrays.omega), form, a, b, W)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return int(self.props.shape[0])

    def create_data(self) -> FastData:
        """Fresh scratch buffers for this model."""
        n = self.n
        dense = self.formulation == "dense"
        return FastData(
            ws=np.zeros((n, kernels.NWORK)),
            Mw=np.zeros((n, n + 4)) if dense else np.zeros((1, 5)),
            body_torque=np.zeros(n),
            hinge_torque=np.zeros(n),
            out=np.zeros(2 * n),
        )


@dataclass
class FastData:
    """Scratch for one thread: workspace, dense scratch, torques and an output buffer.

    ``body_torque`` and ``hinge_torque`` are the constant applied torques (N m) that
    :func:`rhs` uses; set them in place.
    """

    ws: np.ndarray
    Mw: np.ndarray
    body_torque: np.ndarray
    hinge_torque: np.ndarray
    out: np.ndarray


def rhs(model: FastModel, data: FastData, y: np.ndarray, out: np.ndarray | None = None,
        quadratic: bool = True) -> np.ndarray:
    """dy/dt of the exact planar model for y = [theta (rad), dtheta/dt (rad/s)].

    All terms: gravity gradient (Eq. 8 and the tidal forces), Coriolis, the quadratic
    (centripetal) rate terms unless ``quadratic=False``, hinge springs and dampers, and the
    torques in ``data.body_torque`` / ``data.hinge_torque``. Writes into ``out`` (default
    ``data.out``) and returns it; allocates nothing.
    """
    if out is None:
        out = data.out
    if model.formulation == "dense":
        kernels.rhs_dense(model.props, model.omega, model.a, model.b, model.W, data.Mw, y,
                          data.body_torque, data.hinge_torque, quadratic, out)
    else:
        kernels.rhs_recursive(model.props, model.omega, data.ws, y, data.body_torque,
                              data.hinge_torque, quadratic, out)
    return out
