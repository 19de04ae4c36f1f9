# Issue 4 acceptance: rough beam sea (pulse model, Hs 1.2 m, period 8 s) at 5 m/s, from
# t = 30 s when the craft is at speed: no wave hit inside the beam sector once the autopilot has
# read the sea, max roll at most 0.7 of
# the hull's angle of maximum GZ (0.7 * 32 deg = 22.4 deg; docs/plant.md, "Righting curve"), and the
# craft still makes way toward the lead.
name: beam_sea_T8
description: straight lead East at 5 m/s, pulse waves Hs 1.2 m, T 8 s, travelling North (beam)
# On estimates (sea_state_source: estimator): the thesis's pulse barely moves the craft (its heave
# reads Hs 0.005-0.05 m), so the sea_state_estimator reads it through its pulse measurement model
# (Hs, T, direction from the steps at the onsets of the hits; docs/sea_state_estimator.md). It
# needs the onsets of the first 6 hits to read the sea, so beam hits are counted from when the
# autopilot first read a rough sea (waves.hits_after_sea_read; truth-fed that is the waves' start).
sea_state_source: estimator
duration: 120.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 7}
sea:
  waves: {model: pulse, height: 1.2, period: 8.0, direction_deg: 90.0, start_time: 30.0}
expect:
  waves.hits_after_sea_read.beam: {max: 0}
  attitude.max_roll_deg: {max: 22.4}
  waves.capsized: {equals: false}
  progress.made_good_toward_lead_rough_mps: {min: 0.5}
