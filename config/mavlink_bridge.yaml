# mavlink_bridge: the craft's flight controller (ArduPilot Rover) over MAVLink.
# Every parameter of the node at its default (generated from the ParamSpecs).
mavlink_bridge:
  ros__parameters:
    # latitude of the map origin (WGS-84) [deg] range [-89.0, 89.0]
    datum_lat: 57.6
    # longitude of the map origin (WGS-84) [deg] range [-180.0, 180.0]
    datum_lon: 11.6
    # pymavlink connection string (udpin:, udpout:, tcp:, tcpin:, serial device)
    url: "udpin:0.0.0.0:14550"
    # serial baud rate (serial URLs only) [bit/s] range [1200, 4000000]
    baud: 115200
    # how commands are sent one of rc_override, manual_control
    command_mode: "rc_override"
    # system id of the flight controller range [1, 255]
    target_system: 1
    # component id of the flight controller range [0, 255]
    target_component: 1
    # our system id (ArduPilot takes control only from SYSID_MYGCS / MAV_GCS_SYSID) range [1, 255]
    source_system: 255
    # our component id (MAV_COMP_ID_MISSIONPLANNER) range [1, 255]
    source_component: 190
    # path to the 32-byte MAVLink 2 signing key; empty = signing off
    signing_key_file: ""
    # MAVLink 2 signing link id of this link range [0, 255]
    signing_link_id: 1
    # where the signing timestamp persists; empty = <signing_key_file>.timestamp
    signing_timestamp_file: ""
    # how often the signing timestamp is saved [s] range [0.5, 600.0]
    signing_timestamp_save_period: 10.0
    # command send rate [Hz] range [1.0, 50.0]
    rate_hz: 20.0
    # controller command older than this -> zero throttle, neutral steer [s] range [0.05, 5.0]
    cmd_timeout: 0.5
    # no vehicle HEARTBEAT for this long -> link lost [s] range [0.5, 30.0]
    link_timeout: 2.0
    # telemetry (pwc/odom source) older than this -> zero throttle [s] range [0.1, 10.0]
    odom_timeout: 1.0
    # throttle rise per second after a failsafe clears (reconnect) [1/s] range [0.01, 100.0]
    throttle_ramp_rate: 0.5
    # nozzle travel: +-steer_limit maps to the full steering channel [deg] range [1.0, 45.0]
    steer_limit_deg: 24.0
    # RC channel of steering (ArduPilot RCMAP_ROLL) range [1, 18]
    steer_channel: 1
    # RC channel of throttle (ArduPilot RCMAP_THROTTLE) range [1, 18]
    throttle_channel: 3
    # steering channel RCn_MIN [us] range [800, 2200]
    steer_pwm_min: 1000
    # steering channel RCn_TRIM (nozzle centred) [us] range [800, 2200]
    steer_pwm_trim: 1500
    # steering channel RCn_MAX [us] range [800, 2200]
    steer_pwm_max: 2000
    # steering channel RCn_REVERSED
    steer_reversed: false
    # throttle channel RCn_MIN [us] range [800, 2200]
    throttle_pwm_min: 1000
    # throttle channel RCn_TRIM (no throttle) [us] range [800, 2200]
    throttle_pwm_trim: 1500
    # throttle channel RCn_MAX (full throttle) [us] range [800, 2200]
    throttle_pwm_max: 2000
    # throttle channel RCn_REVERSED
    throttle_reversed: false
    # arm the craft when the link first comes up
    arm_on_start: false
    # mode to set when the link first comes up (empty = leave it) one of , MANUAL, HOLD
    mode_on_start: "MANUAL"
    # requested rate of GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD [Hz] range [1.0, 50.0]
    telemetry_rate_hz: 10.0
    # requested rate of GPS_RAW_INT, SYS_STATUS [Hz] range [0.1, 10.0]
    status_rate_hz: 1.0
    # wait this long for a COMMAND_ACK before resending [s] range [0.1, 10.0]
    command_ack_timeout: 1.0
    # resends of a COMMAND_LONG without ACK range [0, 20]
    command_retries: 3
    # period of the start-up mode/arm attempts (arming may be refused for a while after the flight controller boots) [s] range [0.2, 30.0]
    start_retry_period: 2.0
    # how many start-up mode/arm attempts range [1, 1000]
    start_attempts: 30
    # wait between attempts to (re)open the connection [s] range [0.1, 30.0]
    reconnect_period: 1.0
