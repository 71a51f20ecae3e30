"""Post-processing of trajectories: spectral peaks (cycles per orbit) for comparing with modes."""

from __future__ import annotations

from typing import Any

import numpy as np


def _spectrum(res: Any, variable: str, pad: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (cycles per orbit) and one-sided amplitude spectra (nfreq, n)."""
    x = np.asarray(getattr(res, variable), dtype=float)
    orbits = res.orbits
    step = np.diff(orbits)
    if len(orbits) < 8 or not np.allclose(step, step[0], rtol=1e-9, atol=0.0):
        raise ValueError("the spectrum needs at least 8 uniformly spaced samples")
    nt = len(orbits)
    window = np.hanning(nt)
    nfft = int(2 ** np.ceil(np.log2(nt * pad)))
    freqs = np.fft.rfftfreq(nfft, d=float(step[0]))
    mag = np.abs(np.fft.rfft((x - x.mean(axis=0)) * window[:, None], nfft, axis=0))
    return freqs, mag * 2.0 / window.sum()


def band_amplitude(res: Any, low: float, high: float, variable: str = "phi_abs_deg",
                   pad: int = 16) -> np.ndarray:
    """Largest spectral amplitude of each body's signal between ``low`` and ``high`` cycles
    per orbit (same window and scaling as :func:`spectrum_peaks`). Returns (n,)."""
    freqs, mag = _spectrum(res, variable, pad)
    band = (freqs >= low) & (freqs <= high)
    if not band.any():
        raise ValueError(f"no frequency between {low} and {high} cycles per orbit")
    return mag[band].max(axis=0)


def spectrum_peaks(res: Any, count: int = 3, variable: str = "phi_abs_deg",
                   pad: int = 16) -> list[list[tuple[float, float]]]:
    """The strongest spectral lines of each body's signal, in cycles per orbit.

    A Hann window, ``pad``-fold zero padding and a parabolic fit of the log magnitude around
    each local maximum locate the lines; the amplitude is that of a sinusoid of that
    frequency (in the unit of ``variable``). Lines closer than ~2 / duration cycles per orbit
    are not resolved, so use runs many periods long.

    Parameters
    ----------
    res : SimulationResult
        Uniformly sampled in time (the default sampling).
    count : int
        Lines per body, strongest first.
    variable : str
        An attribute of ``res`` of shape (nt, n): ``phi_abs_deg`` (default), ``phi``,
        ``dphi_abs_dtheta``, ...

    Returns
    -------
    list (one per body) of lists of (cycles_per_orbit, amplitude).
    """
    freqs, spectra = _spectrum(res, variable, pad)
    out = []
    for j in range(spectra.shape[1]):
        mag = spectra[:, j]
        peaks = np.nonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] >= mag[2:]))[0] + 1
        peaks = peaks[np.argsort(mag[peaks])[::-1][:count]]
        lines = []
        for k in peaks:
            a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
            shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
            lines.append((float(freqs[k] + shift * (freqs[1] - freqs[0])),
                          float(np.exp(b - 0.25 * (a - c) * shift))))
        out.append(lines)
    return out
