# Issue 4 acceptance: the lead's GNSS is silent for 5 s (t = 50..55 s). With lead_timeout
# 3 s: mode lead_lost, throttle 0 by t = 50 + 3 + 1 s, following resumes when the lead returns.
name: lead_silent
description: straight lead at 5 m/s whose GNSS goes silent for 5 s at t = 50 s
duration: 100.0
real_time_factor: 4.0
lead:
  path: straight
  speed: 5.0
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 5, outages: [[50.0, 55.0]]}
params:
  lead_ingest: {lead_timeout: 3.0}
expect:
  failsafe.lead_lost: {min: 1}
  failsafe.first_lead_lost.throttle_zero_t: {max: 54.0}
  failsafe.first_lead_lost.resumed_t: {max: 70.0}
