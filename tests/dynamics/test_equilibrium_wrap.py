"""Spring-free hinge angles of a three-dimensional equilibrium are reported in (-pi, pi]: the
wrapped state is the same configuration (the dynamics are 2 pi-periodic in such an angle)."""

from __future__ import annotations

import math

import numpy as np

from chainsat.dynamics.spatial_linear import wrap_free_angles
from chainsat.dynamics.spatial_model import SpatialModel, rhs
from chainsat.model import Body, Hinge, Orbit, Spacecraft


def test_wrapping_keeps_the_configuration_and_leaves_sprung_angles_alone():
    sc = Spacecraft((Body("hub", 50.0, (40.0, 30.0, 35.0), l=(1.0, 0.2, 0.1)),
                     Body("arm", 5.0, (1.0, 3.0, 3.0), l=(1.0, 0.0, 0.3), c=(0.5, 0.1, 0.0)),
                     Body("tip", 2.0, (0.5, 0.6, 0.7), c=(0.2, 0.0, 0.1))),
                    (Hinge(kind="revolute", axes=((0.0, 1.0, 0.0),)),
                     Hinge(2.0, kind="revolute", axes=((1.0, 0.0, 0.0),))),
                    Orbit("altitude_km", 500.0))
    model = SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = np.zeros(lay.size)
    y[0] = 1.0
    free, sprung = int(lay.q_start[1]), int(lay.q_start[2])
    y[free], y[sprung] = 0.3 + 6 * math.pi, 0.4 + 2 * math.pi
    y[lay.nq:] = [0.01, -0.02, 0.03, 0.1, -0.2]  # moving, so every term of rhs counts
    wrapped = wrap_free_angles(model, y)
    assert abs(wrapped[free] - 0.3) < 1e-14
    assert wrapped[sprung] == y[sprung]  # a spring makes the angle itself matter
    np.testing.assert_allclose(rhs(model, wrapped)[lay.nq:], rhs(model, y)[lay.nq:],
                               rtol=1e-12, atol=1e-15)
    for angle, expected in ((math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
                            (-0.5, -0.5)):
        y[free] = angle
        assert abs(wrap_free_angles(model, y)[free] - expected) < 1e-14
