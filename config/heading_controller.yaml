# pwc_autopilot_ros heading_controller: every parameter at its default.
# Generated from pwc_autopilot_ros/parameters.py: python -m pwc_autopilot_ros.parameters
/**:
  ros__parameters:
    datum_lat: 57.6  # [deg]
    datum_lon: 11.6  # [deg]
    rate: 20.0  # [Hz]
    steer_limit_deg: 24.0  # [deg]
    gains_mode: scheduled
    zeta: 1.0
    omega_b: 3.0  # [rad/s]
    kp_scale: 1.0
    ki_scale: 1.0
    kd_scale: 1.0
    kp_tuned: 15.0  # [rad/rad]
    ki_tuned: 0.5  # [rad/(rad s)]
    kd_tuned: 5.0  # [rad/(rad/s)]
    integral_zone_deg: 15.0  # [deg]
    integral_limit: 0.1  # [rad]
    cmd_timeout: 0.5  # [s]
    max_dt: 0.2  # [s]
    authority_scheduling: true
    authority_ratio_min: 0.5
    authority_ratio_max: 8.0
    max_lateral_accel: 5.0  # [m/s^2]
