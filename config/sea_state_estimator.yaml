# pwc_autopilot_ros sea_state_estimator: every parameter at its default.
# Generated from pwc_autopilot_ros/parameters.py: python -m pwc_autopilot_ros.parameters
/**:
  ros__parameters:
    datum_lat: 57.6  # [deg]
    datum_lon: 11.6  # [deg]
    publish_rate: 10.0  # [Hz]
    sea_publish_period: 1.0  # [s]
    estimator:
      window: 100.0  # [s]
      min_window: 45.0  # [s]
      segment: 40.0  # [s]
      update_period: 1.0  # [s]
      analysis_rate: 5.0  # [Hz]
      low_cut: 0.04  # [Hz]
      high_cut: 1.0  # [Hz]
      height_sigma_max_lag: 0.5
      heave_natural_frequency: 6.033  # [rad/s]
      heave_damping_ratio: 0.2206
      heave_wave_inertia_ratio: 1.0
      peak_band: 0.35
      calm_height: 0.15  # [m]
      ambiguity_ratio: 1.3
      phase_cycles: 5.0
      phase_max_residual: 0.35  # [rad]
      phase_max_envelope_cv: 0.25
      phase_min_acceleration: 0.005  # [m/s^2]
      phase_low_cut: 0.07  # [Hz]
      phase_harmonics: 4
      hit_lead: 0.05
      pulse_search: 100.0  # [s]
      pulse_cycles: 5
      pulse_threshold: 0.6
      pulse_lag_ratio: 0.8
      pulse_max_residual: 0.02  # [period]
      pulse_max_height_cv: 0.3
      pulse_min_sharpness: 3.0
      pulse_min_jump: 0.05  # [m/s^2]
      pulse_fit_span: 0.1  # [s]
      craft_mass: 348.0  # [kg]
      craft_heave_added_mass: 1025.29  # [kg]
      craft_gm_t: 0.625  # [m]
      craft_gm_l: 3.47  # [m]
      craft_roll_inertia: 85.7  # [kg m^2]
      craft_pitch_inertia: 715.19  # [kg m^2]
      pulse_lever: 0.5  # [m]
      attitude_correction: true
      craft_surge_added_mass: 18.458  # [kg]
      craft_sway_added_mass: 223.504  # [kg]
      craft_sway_damping: 3000.0  # [N s/m]
      craft_lateral_force_depth: 0.224  # [m]
      craft_roll_damping: 40.0  # [N m s/rad]
      craft_pitch_damping: 2292.6  # [N m s/rad]
      craft_pitch_wave_inertia: 750.99  # [kg m^2]
      craft_munk_mass: 0.0  # [kg]
      phase_max_age: 2.0  # [s]
      max_gap: 0.5  # [s]
      hold_time: 10.0  # [s]
      max_specific_force: 156.9  # [m/s^2]
      max_angular_rate: 7.85  # [rad/s]
      max_tilt: 0.7854  # [rad]
      off_surface_margin: 1.3  # [s]
      g: 9.81  # [m/s^2]
