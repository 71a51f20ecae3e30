"""Model-file values that a command-line flag replaces for one run."""

from __future__ import annotations

from dataclasses import replace

from ..errors import ModelError
from ..model import Spacecraft


def with_eccentricity(sc: Spacecraft, eccentricity: float | None) -> Spacecraft:
    """``sc`` on an orbit of eccentricity ``eccentricity`` (``--eccentricity``), else ``sc``.

    The orbit's other fields keep their meaning in the model file: ``altitude_km`` stays the
    perigee altitude, ``radius_km``, ``rate_rad_s`` and ``period_s`` the semi-major axis, mean
    motion and period; the result is the model loaded from the file with that eccentricity.

    Raises
    ------
    ModelError
        Named ``--eccentricity`` when the orbit it gives is impossible (perigee inside the
        planet).
    """
    if eccentricity is None:
        return sc
    try:
        orbit = replace(sc.orbit, eccentricity=eccentricity)
    except ModelError as err:
        raise ModelError("--eccentricity", eccentricity,
                         f"with the model's {err.field} = {err.value!r}: {err.rule}") from None
    return replace(sc, orbit=orbit)
