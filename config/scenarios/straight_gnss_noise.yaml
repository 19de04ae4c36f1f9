# Issue 4 acceptance: straight lead at 5 m/s with GNSS noise 1.5 m at 2 Hz. After the
# catch-up: gap within 30 +- 3 m, gap RMS error <= 1.5 m, cross-track RMS <= 0.5 m.
name: straight_gnss_noise
description: straight lead at 5 m/s, GNSS noise 1.5 m at 2 Hz
duration: 120.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 2}
metrics:
  evaluate_after: 40.0
expect:
  gap.max_abs_error_after_catchup: {max: 3.0}
  gap.rms_error_after_catchup: {max: 1.5}
  cross_track.rms_after_catchup: {max: 0.5}
