"""The sea-state estimator on the plant's simulated IMU (pure, no DDS): pulse-sea phase, calm water."""
import pytest

from pwc_sim_ros.evaluation.sea_estimator_batch import phase_errors, run_case


@pytest.mark.parametrize('gamma_deg', [180.0, 90.0], ids=['head', 'beam'])
def test_pulse_sea_phase_is_within_a_tenth_of_a_period_of_the_true_hits(gamma_deg):
    """The plant's default pulse (slope-sized: 286 N, 143 N m roll, 795 N m pitch at Hs 1.2 m,
    T 6 s; docs/plant.md "Pulse force") through the simulated SBG Ellipse2-D: the onset tracker
    publishes a phase from the first update (45 s of data) and every later hit starts within 0.1
    of a period of r = 0."""
    r = run_case('pulse', 1.2, 6.0, gamma_deg, duration=100.0, record_phase=True)
    e = phase_errors(r)
    assert e['published'] >= 8 and e['missed_after_first'] == 0, r['phase_at_hits']
    assert e['phase_err_max_abs'] <= 0.1, e['phase_errors']
    # a pulse sea moves the craft little: no rough sea is read into it, so no period or direction
    assert r['wave_height'] < 0.15 and r.get('wave_period') is None


def test_calm_water_reads_no_sea():
    r = run_case('none', 0.0, 6.0, 180.0, duration=70.0)
    assert r['wave_height'] < 0.15
    assert r.get('wave_period') is None and r.get('wave_direction') is None and not r['phase_ok']
