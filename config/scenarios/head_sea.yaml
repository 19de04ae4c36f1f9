# Issue 4 acceptance: head sea (pulse model, Hs 1.2 m, T 6 s, waves travelling West against
# a lead going East): throttle during the hit window of each encounter at most 30 % of the
# throttle between waves, judged on the worst encounter (the largest throttle in the hit
# window over the mean between the waves of that encounter), as the pure test does.
name: head_sea
description: straight lead East at 5 m/s into pulse waves Hs 1.2 m, T 6 s, travelling West
# Truth-fed (sea_state_source: truth): the thesis's pulse model pushes the craft for a tenth of each
# encounter and leaves it on the calm surface otherwise, so the craft's own IMU reads a sea of Hs
# ~0.1 m and the sea_state_estimator (rightly) reports no rough sea; docs/deviations.md (issue 13).
sea_state_source: truth
duration: 120.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 8}
sea:
  waves: {model: pulse, height: 1.2, period: 6.0, direction_deg: 180.0, start_time: 30.0}
expect:
  commands.throttle_hit_ratio_worst: {max: 0.3}
  commands.encounters: {min: 5}
  attitude.max_roll_deg: {max: 22.4}
  waves.capsized: {equals: false}
