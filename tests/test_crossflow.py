"""The cross-flow drag of the PWC hull (pwc_sim_ros/physics/crossflow.py; Fossen 2021 sec. 6.4): the
closed forms against a strip sum, the symmetries, the yaw-rate bound it gives, its constants from the
hull, which the plant uses (craft_parameters.py)."""
import numpy as np
import pytest

from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.crossflow import (crossflow_integrals, crossflow_moment,
                                           crossflow_sway_force, derive_from_hull, hoerner_cd, scalar_sign,
                                           strip_crossflow)

HULL = CraftParameters()      # the plant's cross-flow constants


@pytest.mark.parametrize('v,r', [(0.0, 1.0), (0.3, 0.1), (-0.2, 0.7), (1.0, 0.0), (0.5, -0.4), (-2.0, 0.3),
                                 (0.4, 0.4 / 1.675), (0.0, 0.0)])
def test_closed_form_equals_strip_integration(v, r):
    """Fossen's strip sum over a constant-T, constant-C_d lateral plane == the closed forms."""
    a = 0.5 * HULL.length
    x = np.linspace(-a, a, 4001)
    ones = np.ones_like(x)
    y_strip, n_strip = strip_crossflow(v, r, x, HULL.crossflow_draught * ones, HULL.crossflow_cd * ones,
                                       HULL.crossflow_rho)
    assert float(crossflow_moment(v, r, HULL)) == pytest.approx(n_strip, rel=1e-6, abs=1e-9)
    _, i_y = crossflow_integrals(np, np.array(v), np.array(r), a)
    assert -HULL.crossflow_coefficient * float(i_y) == pytest.approx(y_strip, rel=1e-6, abs=1e-9)


def test_no_pure_sway_moment_and_the_pure_sway_drag_is_table3s():
    v = np.linspace(-2.0, 2.0, 9)
    assert np.allclose(crossflow_moment(v, 0.0 * v, HULL), 0.0)        # fore-aft symmetric lateral plane
    assert np.allclose(crossflow_sway_force(v, 0.0 * v, HULL), 0.0)    # pure sway left to Table 3's quadratic sway term
    craft = CraftParameters()
    pure_sway = HULL.crossflow_coefficient * HULL.length             # 1/2 rho T C_d L [N s^2/m^2]
    assert craft.sway_damping_quadratic == pytest.approx(pure_sway, rel=0.25)


def test_moment_opposes_the_yaw_and_is_at_least_the_pure_yaw_moment():
    """|N_cf(v, r)| >= 1/2 rho T C_d a^4 r^2 / 2 for any v: with the jet's largest yaw moment M (at rest)
    the yaw rate is bounded by sqrt(M / that coefficient)."""
    rng = np.random.default_rng(4)
    v, r = rng.normal(0, 2.0, 2000), rng.normal(0, 1.0, 2000)
    k_r = HULL.crossflow_coefficient * (0.5 * HULL.length) ** 4 / 2.0
    n = crossflow_moment(v, r, HULL)
    assert np.all(np.abs(n) >= k_r * r * r * (1.0 - 1e-12)) and np.all(n * r <= 0.0)
    assert k_r == pytest.approx(285.0, rel=0.01)                      # N m s^2/rad^2


def test_constants_come_from_the_hull():
    hull = derive_from_hull()
    assert hull['b_over_2t'] == pytest.approx(2.5, abs=0.01)
    assert HULL.crossflow_draught == pytest.approx(hull['draught'], rel=1e-3)
    assert HULL.crossflow_cd == pytest.approx(hull['cd'], rel=1e-3)
    assert HULL.crossflow_rho == hull['rho'] == 1025.0
    assert hoerner_cd(0.9880) == pytest.approx(0.8284) and hoerner_cd(2.6) == pytest.approx(0.5962)
    assert [scalar_sign(x) for x in (-2.0, 0.0, 3.0)] == [-1.0, 0.0, 1.0]
