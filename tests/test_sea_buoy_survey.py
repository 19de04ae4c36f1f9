"""The perfect buoy's Gaussian sea (pwc_sim_ros.evaluation.sea_buoy_survey, pure): the uncertainty a real craft
publishes is judged in a sea whose component amplitudes are Rayleigh, as a real sea's are."""
import numpy as np

from pwc_sim_ros.evaluation.sea_buoy_survey import buoy_run, gaussian_amplitudes
from pwc_sim_ros.physics.waves import IrregularWaves


def test_gaussian_amplitudes_keep_the_mean_energy_and_make_each_record_vary():
    sea = IrregularWaves(1, 1.2, 6.5, 0.0, seed=1)
    energy = 0.5 * np.sum(sea.amplitude ** 2)                 # m0 of the plant's sea [m^2]
    draws = np.array([0.5 * np.sum(gaussian_amplitudes(sea.amplitude, s) ** 2) for s in range(400)])
    assert abs(np.mean(draws) / energy - 1.0) < 0.03           # the nominal Hs is the Gaussian sea's expectation
    assert np.std(draws) / energy > 0.05                       # but each draw's m0 varies, as a real sea's does
    assert np.array_equal(gaussian_amplitudes(sea.amplitude, 3), gaussian_amplitudes(sea.amplitude, 3))


def test_the_buoy_in_a_gaussian_sea_publishes_a_sigma_with_its_height():
    plant_sea = buoy_run(1.2, 6.5, 180.0, seed=1, duration=100.0)
    gaussian = buoy_run(1.2, 6.5, 180.0, seed=1, duration=100.0, gaussian=True)
    assert gaussian['hs_at_cg'] != plant_sea['hs_at_cg']
    for r in (plant_sea, gaussian):
        assert r['wave_height_sigma'] > 0.0 and r['wave_period_sigma'] > 0.0
        # the surface met and the estimate agree within a few sigma: the sigma is of the right size
        assert abs(r['wave_height'] - r['hs_at_cg']) < 3.0 * r['wave_height_sigma']
