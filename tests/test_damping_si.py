"""The plant's damping in SI (craft_parameters.py, docs/plant.md "Damping"), no ROS.

Table 3 gives dimensionless c's and the thesis evaluates -c rho/2 with rho = 1.0025 read in kg/L. The
plant now carries the products themselves as SI coefficients, equal to the old formula's to the bit, since
Tables 4-5 were met with them (tests/test_plant_identification.py checks the tables themselves).
"""
import math

import numpy as np
import pytest

from pwc_sim_ros.physics import fit_constants
from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.plant_model import PlantModel
from pwc_sim_ros.physics.waves import IrregularWaves

TABLE3_RHO = 1.0025        # Table 3's rho, read in kg/L: only to rebuild the old formula here
RHO_SEA = 1025.0           # [kg/m^3]
QUADRATIC = ('sway', 'heave', 'roll', 'pitch', 'yaw')


def old_formula(c_surge, c_quadratic, c_yaw, draught=0.3):
    """The coefficients as the plant computed them before: -c rho/2 (times a in surge)."""
    out = {'surge_drag_coefficient': -c_surge * TABLE3_RHO / 2.0 * draught,
           'yaw_damping_quadratic': -c_yaw * TABLE3_RHO / 2.0}
    for axis in QUADRATIC[:-1]:
        out['%s_damping_quadratic' % axis] = -c_quadratic * TABLE3_RHO / 2.0
    return out


def full_steer_in_waves(craft, duration=20.0, dt=0.01):
    """20 s at 30 % throttle and full steer in an irregular quartering sea (Hs 1.2 m, Tp 5 s): (steps, 12)."""
    sea = IrregularWaves(1, 1.2, 5.0, 0.7, seed=3,
                         linear_damping=(craft.surge_damping_linear, craft.sway_damping_linear,
                                         craft.heave_damping_linear),
                         lateral_force_depth=craft.lateral_force_depth)
    plant = PlantModel(1, craft=craft, disturbances=[sea])
    plant.reset(nu=[4.0, 0, 0, 0, 0, 0], throttle=0.3)
    rows = []
    for _ in range(int(round(duration / dt))):
        plant.step(0.3, math.radians(24.0), dt)
        rows.append(np.concatenate([plant.eta[0], plant.nu[0]]))
    return np.array(rows)


def test_shipped_coefficients_are_table3s_formula_and_each_one_reaches_the_motion():
    """The shipped SI coefficients are the old -c rho/2 products to the bit (so the plant moves as it
    did when Tables 4-5 were met: a trajectory comparison on top would compare equal inputs), and
    each of them is used: a change of one part in 10^9 shows in a 5 s turn in waves."""
    shipped = CraftParameters()
    for name, value in old_formula(-270.7, -400.0, 0.0).items():
        assert getattr(shipped, name) == value, name
    run = full_steer_in_waves(shipped, duration=5.0)
    # the run exercises every damped axis: a turn with sway, heave, roll and pitch motion
    u, v, w, p, q, r = run[:, 6:].T
    assert np.max(np.abs(v)) > 0.2 and np.max(np.abs(w)) > 0.1 and np.max(np.abs(r)) > 0.5
    assert np.max(np.abs(p)) > 0.05 and np.max(np.abs(q)) > 0.05
    for name in old_formula(-270.7, -400.0, 0.0):
        value = getattr(shipped, name) or 1e-6    # yaw: 0 (the cross-flow is the quadratic yaw damping)
        nudged = full_steer_in_waves(shipped.with_(**{name: value * (1.0 + 1e-9)}), duration=5.0)
        assert not np.array_equal(nudged, run), name


def test_thesis_table3_set_is_table3s_formula():
    t3 = CraftParameters.thesis_table3()
    for name, value in old_formula(-440.0, -400.0, -704.0).items():
        assert getattr(t3, name) == value, name


def test_the_fit_starts_from_the_shipped_constants_inside_its_bounds():
    shipped = CraftParameters()
    x = fit_constants.get_free(shipped)
    assert fit_constants.craft_from(x, shipped) == shipped
    assert all(lo < v < hi or (v == lo == 1.0) or (v == lo == 0.0)
               for v, lo, hi in zip(x, fit_constants.LOWER, fit_constants.UPPER))


def test_drag_coefficients_in_sea_water_are_the_documented_ones():
    """The readings in craft_parameters.py and docs/plant.md: C_d = 2 d / (rho_sea A_ref)."""
    c = CraftParameters()
    L, beam, a = c.length, 2.0 * c.half_width, c.draught
    cd = lambda d, area: 2.0 * d / (RHO_SEA * area)
    assert cd(c.surge_drag_coefficient, a * beam) == pytest.approx(0.18, abs=0.005)              # at rest
    assert cd(c.surge_drag_coefficient / 6.0, a * beam) == pytest.approx(0.029, abs=0.001)       # 5 m/s
    assert cd(c.sway_damping_quadratic, L * a) == pytest.approx(0.39, abs=0.005)
    assert cd(c.sway_damping_quadratic, L * c.crossflow_draught) == pytest.approx(0.50, abs=0.005)
    assert cd(c.heave_damping_quadratic, c.waterplane_area) == pytest.approx(0.078, abs=0.001)
    assert cd(c.roll_damping_quadratic, L * beam ** 4 / 32.0) == pytest.approx(0.74, abs=0.005)
    assert cd(c.pitch_damping_quadratic, beam * L ** 4 / 32.0) == pytest.approx(0.066, abs=0.001)
    # surge resistance at 5 m/s with the linear term: 570 N, R / (m g) = 0.17
    drag = c.surge_drag_coefficient * 25.0 / 6.0 + c.surge_damping_linear * 5.0
    assert drag == pytest.approx(570.0, abs=1.0)
    assert drag / (c.mass * c.gravity) == pytest.approx(0.17, abs=0.005)
