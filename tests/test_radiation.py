"""Heave and pitch radiation (pwc_sim_ros.physics.radiation): Frank close-fit sections against Ursell's
multipole solution of the semicircle and against added_mass.py's Lewis closed forms, the physical limits
of the damping, and the zero-speed strip totals of the PWC hull at its natural frequencies.

The plant does not use this module (docs/plant.md, "Heave and pitch radiation (not yet in the plant)")."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from pwc_sim_ros.physics import added_mass as am
from pwc_sim_ros.physics import radiation as rd
from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.hydrostatics import RHO_SEA_WATER

RHO = RHO_SEA_WATER
G = rd.GRAVITY


def omega_of(xi, length=1.0):
    """omega [rad/s] at nondimensional frequency xi = omega^2 length / g."""
    return math.sqrt(xi * G / length)


@pytest.fixture(scope='module')
def hull():
    return rd.HullRadiation()


@pytest.fixture(scope='module')
def doc():
    return rd.report()


# --- Green function ---------------------------------------------------------------------------------
@pytest.mark.parametrize('a,b', [(-0.5, 0.7), (-0.2, 0.0), (-1.0, 2.5), (-0.05, 0.3)])
def test_wave_integral_closed_form_is_the_principal_value_integral(a, b):
    """-2 PV int exp(k a) cos(k b) / (k - nu) dk, the wave part of G, by direct quadrature (Cauchy weight)."""
    nu = 1.3
    f = lambda k: math.exp(k * a) * math.cos(k * b)
    pv = quad(f, 0.0, 2.0 * nu, weight='cauchy', wvar=nu, limit=400)[0] + \
        quad(lambda k: f(k) / (k - nu), 2.0 * nu, np.inf, limit=800)[0]
    assert float(rd.wave_integral(nu, a, b)) == pytest.approx(pv, rel=1e-7, abs=1e-9)


# --- the semicircle -------------------------------------------------------------------------------
@pytest.mark.parametrize('xi', [0.1, 0.25, 0.5, 1.0, 1.5, 2.0])
def test_semicircle_agrees_with_ursells_multipole_solution(xi):
    """Frank close-fit (32 segments per half, Richardson with 16) against Ursell's (1949) multipole method,
    an independent solution of the same problem (only the wave source's closed form is shared, tested
    above).  Tolerances: a33 0.5 %, b33 3 %: the measured differences are below 0.3 % and 2.1 %
    (the close-fit b33 converges more slowly; with 128 segments it is within 0.05 %)."""
    r = 0.75
    om = omega_of(xi, r)
    a, b = rd.frank_heave(rd.semicircle_contour(r), om, RHO)
    au, bu = rd.ursell_semicircle(r, om, multipoles=20, rho=RHO)
    assert a == pytest.approx(au, rel=5e-3)
    assert b == pytest.approx(bu, rel=3e-2)


def test_semicircle_added_mass_dips_below_its_high_frequency_limit():
    """The shape of Ursell's curve: a33 / (rho pi R^2 / 2) is above 1 at low frequency (logarithmic
    growth), has its minimum near 0.6 around omega^2 R / g = 1 and returns to 1 as omega -> inf; the
    nondimensional damping b33 / (rho pi R^2 / 2 omega) falls monotonically."""
    r = 1.0
    norm = RHO * math.pi * r * r / 2.0
    xis = [0.05, 0.1, 0.5, 1.0, 2.0, 4.0]
    coef = [rd.frank_heave(rd.semicircle_contour(r), omega_of(x), RHO) for x in xis]
    ca = [a / norm for a, _ in coef]
    cb = [b / (norm * omega_of(x)) for (_, b), x in zip(coef, xis)]
    assert ca[0] > ca[1] > 1.0 and 0.55 < ca[3] < 0.65 and min(ca) == ca[3]
    assert ca[-1] < 1.0 and ca[-1] > ca[-2]
    assert all(x > y for x, y in zip(cb, cb[1:]))


def test_infinite_frequency_limit_is_the_lewis_closed_form_of_added_mass_py():
    """omega -> inf: the close-fit result on a Lewis form equals ``added_mass.lewis_heave`` (0.2 %: the
    measured error is 0.06 % for the circle; chords of a curved contour)."""
    cases = [(0.75, 0.75, math.pi * 0.75 ** 2 / 2.0),             # semicircle
             (0.75, 0.30, math.pi * 0.75 * 0.30 / 2.0),          # eq. 48's half-ellipse
             (0.5812, 0.2325, 0.5812 * 0.2325)]                  # the hull's aft V (sigma 0.5)
    for b, d, area in cases:
        m, a1, a3, _ = am.lewis_coefficients(b, d, area)
        a_inf, b_inf = rd.frank_heave(rd.lewis_contour(m, a1, a3), math.inf, RHO)
        assert a_inf == pytest.approx(am.lewis_heave(m, a1, a3, RHO), rel=2e-3)
        assert b_inf == 0.0
    # the omega = inf path is the limit of the frequency-dependent problem: Ursell's semicircle at
    # omega^2 R / g = 100 (close-fit results above nu R 4.78 are spoilt by irregular frequencies)
    r = 0.75
    a_inf = rd.frank_heave(rd.semicircle_contour(r), math.inf, RHO)[0]
    a_hi, b_hi = rd.ursell_semicircle(r, omega_of(100.0, r), multipoles=20, rho=RHO)
    assert a_hi == pytest.approx(a_inf, rel=1e-2) and a_hi < a_inf
    assert b_hi < 1e-5 * a_inf * omega_of(100.0, r)


@pytest.mark.parametrize('shape', ['semicircle', 'lewis V', 'hull V'])
def test_long_wave_damping_is_rho_omega_beam_squared(shape):
    """omega -> 0: b33 -> rho omega B_wl^2 = 4 rho omega b^2 for any section, whatever its shape.
    Derivation a reviewer can redo: the radiated energy flux on both sides rho g^2 A_r^2 / (2 omega) against
    B omega^2 / 2 gives b33 = rho g^2 (A_r / xi)^2 / omega^3; the 2-D Haskind relation
    |X3| = rho g a (A_r / xi) / nu
    and the long-wave Froude-Krylov force |X3| = rho g a B_wl give A_r / xi = nu B_wl (Newman 1962,
    "The exciting forces on fixed bodies in waves"; Faltinsen 1990, "Sea loads", ch. 3).  Tolerance: at
    omega^2 b / g = 1e-4 within 0.5 % (measured 0.11 % for the semicircle), and the ratio rises towards 1."""
    b, d = (0.75, 0.75) if shape == 'semicircle' else (0.5812, 0.2325)
    if shape == 'semicircle':
        contour = rd.semicircle_contour(b)
    elif shape == 'lewis V':
        contour = rd.lewis_contour(*am.lewis_coefficients(b, d, b * d)[:3])
    else:
        contour = rd.v_contour(b, d)
    ratios = []
    for xi in (1e-2, 1e-3, 1e-4):
        om = omega_of(xi, b)
        ratios.append(rd.frank_heave(contour, om, RHO)[1] / (4.0 * RHO * b * b * om))
    assert ratios[-1] == pytest.approx(1.0, abs=5e-3)
    assert ratios[0] < ratios[1] < ratios[2]


def test_damping_vanishes_at_zero_frequency_and_is_never_negative(hull):
    """b33 -> 0 as omega -> 0 (b33 ~ omega at low frequency: the radiated wave's amplitude goes to zero
    while its length grows) and b33 >= 0 at every frequency (it is the energy radiated in waves)."""
    r = 0.75
    c = rd.semicircle_contour(r)
    b_small = [rd.frank_heave(c, om, RHO)[1] for om in (0.02, 0.04, 0.08)]
    peak = max(rd.frank_heave(c, om, RHO)[1] for om in (1.0, 2.0, 3.0))
    assert b_small[0] < 0.05 * peak and b_small[0] < b_small[1] < b_small[2]
    assert b_small[1] / b_small[0] == pytest.approx(2.0, rel=0.15)      # linear in omega
    for om in np.linspace(0.25, rd.OMEGA_MAX, 12):
        assert rd.frank_heave(c, om, RHO)[1] >= 0.0
        a, b = hull.sectional(om)
        assert np.all(b >= 0.0) and np.all(b[a > 0.0] > 0.0)          # dry stations (the bow point) give 0


# --- strip theory over the hull --------------------------------------------------------------------
def test_strip_totals_at_infinite_frequency_are_added_mass_pys_z_wdot_and_m_qdot(hull):
    strips = am.pwc_added_mass()
    inf = hull.at(math.inf)
    assert inf.a33 == pytest.approx(strips.z_wdot, rel=2e-3)       # 1025.3 kg
    assert inf.a55 == pytest.approx(strips.m_qdot, rel=2e-3)       # 528.0 kg m^2
    assert inf.b33 == 0.0 and inf.b55 == 0.0


def test_irregular_frequency_check_finds_the_spike_and_the_working_range_is_clear_of_it(hull):
    smooth = rd.irregular_frequency_check(hull, np.linspace(4.0, rd.OMEGA_MAX, 8))
    spiky = rd.irregular_frequency_check(hull, np.linspace(7.6, 8.4, 9))
    assert smooth < 0.04                    # the curvature of A33 alone: 0.020 measured
    assert spiky > 0.1


def test_natural_frequencies_are_solved_with_the_frequency_dependent_added_mass(doc, hull):
    """omega_n^2 (m + A33(omega_n)) = rho g A_wp and omega_n^2 (I_yy + A55(omega_n)) = m g GM_L with the
    plant's constants; the damping ratio B / (2 (M + A) omega_n) there.  A(omega_n) < A(inf), so omega_n
    is above the A(inf) estimate (6.03 and 4.07 rad/s).  Cross-check against the lost branch's Frank
    numbers at those A(inf) frequencies (B33 3781 N s/m at 6.03, B55 2296 N m s/rad at 4.07): within 5 %."""
    cp = CraftParameters()
    h, p = doc['heave'], doc['pitch']
    heave = rd.natural_mode(hull, 'heave', cp.heave_stiffness, cp.mass)
    pitch = rd.natural_mode(hull, 'pitch', cp.pitch_stiffness, cp.inertia[1])
    r = hull.at(heave.omega_n)
    assert heave.omega_n ** 2 * (cp.mass + r.a33) == pytest.approx(cp.heave_stiffness, rel=1e-5)
    assert heave.zeta == pytest.approx(r.b33 / (2.0 * (cp.mass + r.a33) * heave.omega_n), rel=1e-9)
    r = hull.at(pitch.omega_n)
    assert pitch.omega_n ** 2 * (cp.inertia[1] + r.a55) == pytest.approx(cp.pitch_stiffness, rel=1e-5)
    inf = hull.at(math.inf)
    w_inf_h = math.sqrt(cp.heave_stiffness / (cp.mass + inf.a33))
    w_inf_p = math.sqrt(cp.pitch_stiffness / (cp.inertia[1] + inf.a55))
    assert w_inf_h == pytest.approx(6.03, abs=0.01) and w_inf_p == pytest.approx(4.07, abs=0.01)
    assert heave.omega_n > w_inf_h and pitch.omega_n > w_inf_p
    assert hull.at(w_inf_h).b33 == pytest.approx(3781.0, rel=0.05)
    assert hull.at(w_inf_p).b55 == pytest.approx(2296.0, rel=0.05)
    # the figures docs/plant.md quotes
    assert h['omega_n_rad_s'] == pytest.approx(heave.omega_n, abs=1e-3) == pytest.approx(6.58, abs=0.01)
    assert p['omega_n_rad_s'] == pytest.approx(4.23, abs=0.01)
    assert h['damping_ratio'] == pytest.approx(0.24, abs=0.01)
    assert p['damping_ratio'] == pytest.approx(0.41, abs=0.01)
    # the radiation damping is well above the plant's current linear estimates (1500 N s/m, 300 N m s/rad)
    assert heave.damping > 2.0 * cp.heave_damping_linear and pitch.damping > 5.0 * cp.pitch_damping_linear


def test_cli_prints_the_table_and_the_natural_frequencies(capsys, doc):
    rd.main()
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[1].split()[:3] == ['omega', 'rad/s', 'A33']
    assert any(line.startswith('heave: omega_n') for line in lines)
    assert any(line.startswith('pitch: omega_n') for line in lines)
    printed = json.loads(lines[-1])
    assert printed['plant_uses_this'] is False
    assert [r['omega_rad_s'] for r in printed['table']] == list(rd.OMEGAS)
    assert printed['heave'] == doc['heave'] and printed['pitch'] == doc['pitch']
