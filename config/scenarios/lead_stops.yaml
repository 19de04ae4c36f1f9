# Issue 4 acceptance: the lead decelerates to a stop at 0.5 m/s^2. The craft stops behind
# it and is never closer than 20 m.
name: lead_stops
description: lead runs 300 m East at 5 m/s then brakes to a stop at 0.5 m/s^2
duration: 120.0
real_time_factor: 4.0
lead:
  path: waypoints
  waypoints: [[330.0, 0.0]]
  speed: 5.0
  max_acceleration: 0.5
  stop_at_end: true
  start_pose: [30.0, 0.0, 0.0]
  gnss: {rate: 2.0, noise: 1.5, latency: 0.2, seed: 4}
expect:
  distance_to_lead.min: {min: 20.0}
  gap.min: {min: 20.0}
  progress.craft_final_speed: {max: 0.3}
