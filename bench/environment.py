"""The cost of the environment's loads in the loop: a 10-orbit run of two_wing_hub with all
four environments on (exponential atmosphere, solar pressure with conical shadow, dipole
field, plates on every body and a residual dipole) against the gravity-gradient-only run,
side by side, both on the compiled backend after a warm-up.

``python bench/environment.py`` prints one line per run and their ratio.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import chainsat
from chainsat.io.model_file import loads
from chainsat.simulation import OutputTimes
from chainsat.simulation.spatial import simulate_spatial

ROOT = Path(__file__).resolve().parents[1]
ORBITS = 10.0
REPEATS = 3

ENVIRONMENT = """
[environment]
atmosphere = "exponential"
solar_pressure = true
shadow = "conical"
magnetic_field = "dipole"

[[surface]]
body = "hub"
area_m2 = 4.0
normal = [0.0, 1.0, 0.0]
center_m = [0.05, 1.0, 0.0]
absorbed = 0.6
specular = 0.2
diffuse = 0.2

[[surface]]
body = "hub"
area_m2 = 4.0
normal = [1.0, 0.0, 0.0]
center_m = [1.0, 0.05, 0.0]

[[surface]]
body = "wing_up"
area_m2 = 12.0
normal = [0.0, 1.0, 0.0]
center_m = [3.0, 0.0, 0.0]
two_sided = true
absorbed = 0.8
specular = 0.1
diffuse = 0.1

[[surface]]
body = "wing_down"
area_m2 = 12.0
normal = [0.0, 1.0, 0.0]
center_m = [-3.0, 0.0, 0.0]
two_sided = true
absorbed = 0.8
specular = 0.1
diffuse = 0.1

[[surface]]
body = "sensor_boom"
area_m2 = 0.1
normal = [1.0, 0.0, 0.0]
center_m = [0.0, 1.0, 0.0]
two_sided = true
"""


def plated() -> chainsat.Spacecraft:
    """two_wing_hub with an orbit in space, every environment and plates on every body."""
    text = (ROOT / "examples" / "two_wing_hub.toml").read_text()
    text = text.replace("[orbit]\naltitude_km = 550.0",
                        "[orbit]\naltitude_km = 550.0\ninclination_deg = 97.6\n"
                        'epoch = "2027-03-20T12:00:00Z"')
    text = text.replace('[[body]]\nname = "hub"', '[[body]]\nname = "hub"\n'
                        "residual_dipole_A_m2 = [0.0, 0.0, 0.5]", 1)
    return loads(text + ENVIRONMENT, "two_wing_hub+environment")


def timed(sc, environment: bool) -> tuple[float, object]:
    times = []
    res = None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        res = simulate_spatial(sc, OutputTimes(ORBITS, 200), progress=False,
                               environment=environment)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), res


def main() -> None:
    sc = plated()
    simulate_spatial(sc, OutputTimes(0.05, 20), progress=False, environment=True)  # compile
    simulate_spatial(sc, OutputTimes(0.05, 20), progress=False)
    bare, r0 = timed(sc, False)
    env, r1 = timed(sc, True)
    print(f"two_wing_hub, {ORBITS:g} orbits, compiled DOP853 rtol 1e-10 (median of {REPEATS}):")
    print(f"  gravity gradient only        {bare:8.3f} s  ({r0.message})")
    print(f"  all four environments        {env:8.3f} s  ({r1.message})")
    print(f"  ratio                        {env / bare:8.2f}")


if __name__ == "__main__":
    main()
