# Issue 4 acceptance: the thesis's hexagon (6.4) at 5 m/s. Never closer than 20 m, never
# further than 50 m after the catch-up, cross-track RMS <= 1.5 m, and the craft turns where
# the lead turned (each of the lead's turns matched by a craft turn within 10 m).
name: hexagon
description: thesis hexagon (side 150 m) at 5 m/s, calm water
duration: 215.0
real_time_factor: 4.0
lead:
  path: hexagon
  speed: 5.0
  hexagon_side: 150.0
  laps: 1
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 3}
metrics:
  evaluate_after: 40.0
expect:
  gap.min: {min: 20.0}
  gap.max_after_catchup: {max: 50.0}
  cross_track.rms_after_catchup: {max: 1.5}
  turns.max_offset_m: {max: 10.0}
