"""The sea-state estimator on the plant's simulated IMU (pure, no DDS): pulse-sea phase, calm water."""
import math

from pwc_sim_ros.evaluation.sea_estimator_batch import run_case


def test_pulse_head_sea_phase_is_within_a_tenth_of_a_period_of_the_true_hits():
    """The tracker on the pulse of the former height scaling (3333 N, 1667 N m at Hs 1.2 m): the
    slope-sized pulse (286 N, 795 N m in pitch, docs/plant.md "Pulse force") moves the IMU so little
    that the tracker publishes 4 phases in 100 s, drifting to 0.13 of a period; the pulse scenarios
    are truth-fed (docs/deviations.md)."""
    r = run_case('pulse', 1.2, 6.0, 180.0, duration=100.0, record_phase=True,
                 plant={'waves.pulse_scaling': 'height'})
    errors = [((p + 0.5) % 1.0) - 0.5 for _t, p in r['phase_at_hits'] if p is not None]
    assert len(errors) >= 8, r['phase_at_hits']          # published once the tracker holds 5 cycles
    assert max(abs(e) for e in errors) <= 0.1, errors
    # a pulse sea moves the craft little: no rough sea is read into it, so no period or direction
    assert r['wave_height'] < 0.15 and r.get('wave_period') is None


def test_calm_water_reads_no_sea():
    r = run_case('none', 0.0, 6.0, 180.0, duration=70.0)
    assert r['wave_height'] < 0.15
    assert r.get('wave_period') is None and r.get('wave_direction') is None and not r['phase_ok']
