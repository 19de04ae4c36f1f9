"""The plant's roll restoring from the hull's righting curve (pwc_sim_ros.physics.righting): the table is
the hull's GZ, the plant heels to where m g GZ balances a steady moment, rights itself from beyond the old
60 deg latch, and capsizes past the angle of vanishing stability, on the one-craft and the batch path."""
import math

import numpy as np
import pytest

from pwc_sim_ros.physics.actuators import ActuatorParameters
from pwc_sim_ros.physics.craft_parameters import CraftParameters, RollRestoring
from pwc_sim_ros.physics.hydrostatics import Hydrostatics, pwc_hull
from pwc_sim_ros.physics.plant_model import PlantModel
from pwc_sim_ros.physics.righting import RightingCurve, hull_gz_table

DT = 0.01
WEIGHT = 348.0 * 9.81


class SteadyRoll:
    """A constant roll moment [N m] on every craft."""

    def __init__(self, moments):
        self.tau = np.zeros((len(moments), 6))
        self.tau[:, 3] = moments

    def update(self, t, eta, nu):
        return self.tau


@pytest.fixture(scope='module')
def curve():
    return RightingCurve.hull(348.0, 9.81)


def test_table_is_the_hulls_curve_and_the_capsize_angle_its_vanishing_angle(curve):
    hs = Hydrostatics(pwc_hull())
    for deg in (3.7, 17.2, 32.0, 55.5, 91.0, 140.3):
        phi = math.radians(deg)
        assert curve.moment_scalar(phi) == pytest.approx(WEIGHT * hs.gz(phi), abs=WEIGHT * 2e-4)
        assert curve.moment_scalar(-phi) == pytest.approx(-curve.moment_scalar(phi))
        assert float(curve.moment(np.array([phi]))[0]) == pytest.approx(curve.moment_scalar(phi), rel=1e-12)
    assert curve.gm == pytest.approx(0.622, abs=0.002)                  # within 0.5 % of eq. 43's 0.625 m
    _, gz, max_deg, vanishing_deg = hull_gz_table()
    assert 28.0 < max_deg < 36.0 and float(gz.max()) == pytest.approx(0.235, abs=0.002)
    assert math.degrees(CraftParameters().capsize_roll) == pytest.approx(vanishing_deg, abs=0.1)


@pytest.mark.parametrize('n', [1, 3])
def test_steady_moment_heels_the_craft_to_its_gz_and_beyond_the_maximum_capsizes_it(curve, n):
    k_max = WEIGHT * float(hull_gz_table()[1].max())
    moments = [0.5 * k_max, 0.9 * k_max, 1.1 * k_max][:n] if n > 1 else [0.5 * k_max]
    plant = PlantModel(n=n, actuators=ActuatorParameters.ideal(), disturbances=[SteadyRoll(moments)])
    plant.run(0.3, 0.0, 20.0, DT)
    heel = np.degrees(plant.eta[:, 3])
    # the linear eq. 38 would heel 0.5 k_max to 10.4 deg; the hull's curve softens above the deck edge
    expect = [math.degrees(curve_heel(curve, m)) for m in moments[:2]]
    assert heel[0] == pytest.approx(expect[0], abs=0.3) and not plant.capsized[0]
    if n > 1:
        assert heel[1] == pytest.approx(expect[1], abs=0.3) and heel[1] < 32.0 and not plant.capsized[1]
        assert plant.capsized[2] and plant.thrust[2] == 0.0 and heel[2] > 120.0


def curve_heel(curve, moment):
    """Heel [rad] below the maximum of GZ where curve's moment equals ``moment`` (bisection)."""
    lo, hi = 0.0, math.radians(30.0)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if curve.moment_scalar(mid) < moment else (lo, mid)
    return 0.5 * (lo + hi)


def test_released_at_70_deg_rights_itself_at_95_deg_capsizes_and_thrust_ends():
    plant = PlantModel(n=1, actuators=ActuatorParameters.ideal())
    plant.reset(eta=[0, 0, 0, math.radians(70.0), 0, 0])      # past the old 60 deg latch
    plant.run(0.5, 0.0, 10.0, DT)
    assert not plant.capsized[0] and abs(math.degrees(plant.eta[0, 3])) < 5.0 and plant.thrust[0] > 100.0
    for n in (1, 2):
        plant = PlantModel(n=n, actuators=ActuatorParameters.ideal())
        plant.reset(eta=[0, 0, 0, math.radians(95.0), 0, 0])
        plant.step(0.5, 0.0, DT)
        assert np.all(plant.capsized)
        plant.run(0.5, 0.0, 10.0, DT)
        assert np.all(plant.capsized) and np.all(plant.thrust == 0.0)
        assert np.all(np.degrees(np.abs(plant.eta[:, 3])) > 120.0)    # lies over, towards the inverted rest


def test_linear_restoring_kept_for_comparison_is_eq_38():
    craft = CraftParameters(roll_restoring=RollRestoring.LINEAR)
    assert craft.righting_curve().moment_scalar(0.8) == pytest.approx(348.0 * 9.81 * 0.625 * 0.8)
    with pytest.raises(ValueError):
        CraftParameters(roll_restoring='box').righting_curve()


def test_the_hull_curve_is_built_once_per_mass():
    """restoring_force calls craft.righting_curve() every time: the GZ table is not rebuilt."""
    assert CraftParameters().righting_curve() is CraftParameters().righting_curve()
    assert CraftParameters(mass=400.0).righting_curve() is not CraftParameters().righting_curve()
