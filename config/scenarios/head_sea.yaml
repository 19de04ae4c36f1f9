# Issue 4 acceptance: head sea (pulse model, Hs 1.2 m, T 6 s, waves travelling West against
# a lead going East): throttle during the hit window of each encounter at most 30 % of the
# throttle between waves, judged on the worst encounter (the largest throttle in the hit
# window over the mean between the waves of that encounter), as the pure test does, from when
# the autopilot first read a rough sea (commands.judged_from_t).
name: head_sea
description: straight lead East at 5 m/s into pulse waves Hs 1.2 m, T 6 s, travelling West
# On estimates (sea_state_source: estimator): the thesis's pulse barely moves the craft (its heave
# reads Hs 0.005-0.05 m), so the sea_state_estimator reads it through its pulse measurement model
# (Hs, T, direction from the steps at the onsets of the hits; docs/sea_state_estimator.md). It
# publishes from the first update holding 6 onsets (t ~ 54 s); the hit-window ratio is judged on
# the phase it publishes.
sea_state_source: estimator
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
