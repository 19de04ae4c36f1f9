# Issue 14 acceptance, rough-sea half: an irregular head sea (JONSWAP Hs 1.5 m, Tp 6 s, waves
# travelling West against a lead going East at 5 m/s), read by the craft's own sea_state_estimator.
# The head-sea strategy cannot keep 5 m/s, and leash/status says so: the leash does not hold and it
# advises a lower lead speed. tests/test_ros_status_advice.py then runs the same sea with the lead at
# the advised speed (the second half of the check: the craft keeps it within 10 %).
name: rough_head_sea_advice
description: straight lead East at 5 m/s into an irregular head sea Hs 1.5 m, Tp 6 s; leash/status's advice
sea_state_source: estimator
duration: 120.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 3}
sea:
  waves: {model: irregular, height: 1.5, period: 6.0, direction_deg: 180.0, seed: 1}
metrics:
  advice_after: 90.0                # the estimator's first estimate is at 45 s; the head mode settles after
expect:
  leash_status.holds_fraction: {max: 0.2}
  leash_status.advised_lead_speed_mean: {max: 4.0, min: 1.0}
  gap.min: {min: 20.0}
  attitude.max_roll_deg: {max: 22.4}
  waves.capsized: {equals: false}
  failsafe.lead_lost: {max: 0}
