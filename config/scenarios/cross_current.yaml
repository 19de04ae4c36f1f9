# Issue 4 acceptance: a 1 m/s current across the track (flowing North, lead going East):
# cross-track RMS <= 2 m.
name: cross_current
description: straight lead at 5 m/s, 1 m/s current flowing North across the track
duration: 120.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 6}
sea:
  current: {speed: 1.0, direction_deg: 90.0}
metrics:
  evaluate_after: 40.0
expect:
  cross_track.rms_after_catchup: {max: 2.0}
