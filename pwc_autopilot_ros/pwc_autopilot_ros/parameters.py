"""ROS parameters of the autopilot's nodes but mavlink_bridge, and the logic's configurations built from them.

Pure Python (no rclpy): each node declares ``<NODE>_PARAMS`` (a tuple of
``ParamSpec``) and builds its logic from the validated values dict with
``build_<node>(values)``. Defaults come from the logic's dataclasses, so a
default changed there is the node's default too (config/<node>.yaml must then
follow: tests/test_configs.py says so).

Naming: the contract's names are flat (reference_generator ``leash_distance``,
``leash_min``, ``leash_max``, ``speed_max``, ``autostart``; lead_ingest
``lead_timeout``; heading_controller ``steer_limit_deg``; every node
``datum_lat``, ``datum_lon``); the other members of a nested parameter set are
dotted (``leash.k_gap``, ``filter.accel_noise``), which a params file writes
as nested keys. Both controllers call their input-staleness timeout
``cmd_timeout`` (the logic's ``stale_timeout``).

A cross-field rule the logic insists on (leash_min < leash_distance <
leash_max, rough_exit_height <= rough_enter_height) is checked by
``build_*``, which raises CrossParameterError naming every parameter of the
rule with its value, so a bad combination is refused with one line at start-up,
and a runtime set is refused naming the parameter being set first.
"""
from __future__ import annotations

import dataclasses
from typing import Dict, Iterable, Mapping, Optional, Tuple

from pwc_msgs_py.params import CrossParameterError, ParameterError, ParamSpec, datum_specs

from pwc_autopilot_ros.reference.breadcrumbs import BreadcrumbParams
from pwc_autopilot_ros.reference.guidance import GuidanceParams
from pwc_autopilot_ros.control.heading import HeadingControllerParams
from pwc_autopilot_ros.lead.drift_check import DriftCheckConfig
from pwc_autopilot_ros.lead.filter import LeadFilterParams
from pwc_autopilot_ros.lead.validation import LeadValidationParams
from pwc_autopilot_ros.lead.wire_adaptor import AdaptorConfig, WireFormat, check_url
from pwc_autopilot_ros.reference.leash import LeashParams
from pwc_autopilot_ros.reference.generator import ReferenceGeneratorParams
from pwc_autopilot_ros.sea.state_classifier import SeaStateParams
from pwc_autopilot_ros.sea.estimator import SeaEstimatorParams
from pwc_autopilot_ros.sea.strategy import SeaStrategyParams
from pwc_autopilot_ros.control.scheduled import GainsMode
from pwc_autopilot_ros.control.surge import SurgeControllerParams

# A field table row: field -> (ROS name or None = prefix + field, description, unit, min, max)
# (for str fields min is the tuple of choices and max is None; for bools both are None).
_Row = Tuple[Optional[str], str, str, object, Optional[float]]


def _group(cls, prefix: str, rows: Mapping[str, _Row], skip: Iterable[str] = (),
           dynamic: bool = True) -> Tuple[ParamSpec, ...]:
    """ParamSpecs for the fields of dataclass cls, defaults from the dataclass."""
    defaults = cls()
    specs = []
    for f in dataclasses.fields(cls):
        if f.name in skip or dataclasses.is_dataclass(getattr(defaults, f.name)):
            continue
        if f.name not in rows:
            # a field added to the logic and not yet given a range here: exposed with a
            # generous range around its default, so it is still a (documented) parameter
            specs.append(_fallback_spec(prefix + f.name, getattr(defaults, f.name), dynamic))
            continue
        name, desc, unit, lo, hi = rows[f.name]
        default = getattr(defaults, f.name)
        name = name or prefix + f.name
        if isinstance(default, str):
            specs.append(ParamSpec(name, default, desc, unit, choices=tuple(lo), dynamic=dynamic))
        elif isinstance(default, bool):
            specs.append(ParamSpec(name, default, desc, unit, dynamic=dynamic))
        else:
            specs.append(ParamSpec(name, default, desc, unit, min=lo, max=hi, dynamic=dynamic))
    return tuple(specs)


def _fallback_spec(name: str, default, dynamic: bool) -> ParamSpec:
    desc = '(no documented range yet: see the logic dataclass)'
    if isinstance(default, bool):
        return ParamSpec(name, default, desc, dynamic=dynamic)
    if isinstance(default, (int, float)):
        lo, hi = (0, 10 * max(abs(default), 1)) if default >= 0 else (10 * default, 0)
        return ParamSpec(name, default, desc, min=lo, max=hi, dynamic=dynamic)
    if isinstance(default, str):
        return ParamSpec(name, default, desc, choices=(default,), dynamic=dynamic)
    raise TypeError(f'{name}: cannot expose {default!r} as a parameter')


def _values_for(cls, prefix: str, values: Mapping[str, object], renames: Mapping[str, str] = (),
                **extra):
    """cls(**fields) from values (field f <- values[renames.get(f, prefix + f)])."""
    renames = dict(renames)
    kw = {}
    for f in dataclasses.fields(cls):
        key = renames.get(f.name, prefix + f.name)
        if key in values:
            kw[f.name] = values[key]
    kw.update(extra)
    return cls(**kw)


def _node_rate(default: float = 20.0, what: str = 'output') -> ParamSpec:
    return ParamSpec('rate', default, f'{what} rate on the node clock (simulated time under use_sim_time)',
                     'Hz', min=1.0, max=200.0, dynamic=False)


# ------------------------------------------------------------------ lead_ingest
_FILTER_ROWS: Dict[str, _Row] = {
    'accel_noise': (None, 'process noise of the constant-velocity filter, white acceleration 1-sigma',
                    'm/s^2', 0.01, 10.0),
    'position_noise': (None, 'fix noise used when a fix comes without covariance (1-sigma)', 'm', 0.05, 50.0),
    'min_position_noise': (None, 'floor on the fix noise (1-sigma)', 'm', 0.01, 10.0),
    'velocity_noise': (None, 'noise of a velocity measurement (1-sigma)', 'm/s', 0.01, 10.0),
    'initial_velocity_sigma': (None, 'velocity 1-sigma at initialisation', 'm/s', 0.1, 50.0),
    'gate_probability': (None, 'chi-square (2 dof) Mahalanobis gate probability', '', 0.9, 0.9999999),
    'gate_reinit_count': (None, 'consecutive mutually consistent gate rejections that re-initialise the filter',
                          '', 2, 100),
    'max_lead_speed': (None, 'fastest credible lead speed (velocity measurements above it are rejected)',
                       'm/s', 1.0, 100.0),
    'course_speed_threshold': (None, 'course over ground frozen below this speed', 'm/s', 0.0, 5.0),
    'course_sigma_factor': (None, 'course frozen below this many 1-sigma of the speed estimate', '', 0.0, 10.0),
    'lead_timeout': ('lead_timeout', 'no accepted lead measurement for this long: lead lost (contract)',
                     's', 0.1, 60.0),
    'accel_noise_position_only': (None, 'process noise (white acceleration 1-sigma) while no lead velocity is '
                                  'measured: the lead\'s turns must be followed from positions alone', 'm/s^2',
                                  0.01, 10.0),
    'nis_smoothing': (None, 'EWMA weight of the manoeuvre detector (normalised innovation squared)', '', 0.01, 1.0),
    'manoeuvre_nis_low': (None, 'NIS/2 up to which a position-only lead counts as steady (accel_noise)', '', 0.1, 50.0),
    'manoeuvre_nis_high': (None, 'NIS/2 of a full manoeuvre (accel_noise_position_only)', '', 0.2, 100.0),
    'velocity_timeout': (None, 'no lead velocity measurement for this long: position-only process noise', 's',
                         0.1, 60.0),
    'r_forgetting': (None, 'Sage-Husa fading factor of the innovation-matched fix noise scale', '', 0.5, 0.999),
    'r_scale_min': (None, 'lowest scale on the reported fix variance', '', 0.01, 1.0),
    'r_scale_max': (None, 'highest scale on the reported fix variance (16: a sigma misreported by 4x)', '',
                    1.0, 400.0),
    'r_scale_initial': (None, 'scale on the reported fix variance before any is learnt (4: a sigma misreported '
                        'by 2, the common case of cheap receivers; an honest receiver is learnt in some ten fixes)',
                        '', 0.01, 400.0),
    'position_only_speed_lag': (None, '1-sigma added to the reported speed of a lead without velocity measurements, '
                                'for its braking seen late', 'm/s', 0.0, 5.0),
    'braking_cusum_drift': (None, 'reference value k of the braking CUSUM on the normalised along-track innovation '
                            'of a position-only lead (per fix)', '', 0.0, 5.0),
    'braking_cusum_threshold': (None, 'decision interval h of the braking CUSUM', '', 0.5, 50.0),
    'braking_velocity_sigma': (None, 'along-track velocity 1-sigma re-opened when the CUSUM detects braking', 'm/s',
                               0.0, 10.0),
    'r_adapt_after': (None, 'position updates after (re)initialisation before the fix noise scale adapts', '',
                      1, 100),
    'gate_widen_factor': (None, 'covariance multiplier per consecutive gate rejection', '', 1.0, 10.0),
    'ride_through_fixes': (None, 'missed fixes in a row (at the source\'s own interval) never declared lost', '',
                           0, 20),
    'ride_through_max': (None, 'the ride-through never stretches the lost timeout beyond this', 's', 0.1, 60.0),
    'smoother_lag': (None, 'lag of the fixed-lag RTS smoothed lead position on leash/lead_smoothed, the '
                     'breadcrumbs of a position-only lead; 0 = not published', 's', 0.0, 30.0),
}
_VALIDATION_ROWS: Dict[str, _Row] = {
    'future_tolerance': (None, 'a stamp this far ahead of the node clock is still accepted', 's', 0.0, 10.0),
    'max_age': (None, 'a measurement older than this on arrival is rejected', 's', 0.1, 60.0),
    'max_range': (None, 'a position further than this from the datum is rejected', 'm', 100.0, 1e6),
}
LEAD_INGEST_PARAMS: Tuple[ParamSpec, ...] = datum_specs() + (
    _node_rate(20.0, 'leash/lead'),
    ParamSpec('inputs.fix', True, 'listen to lead/fix (sensor_msgs/NavSatFix)', dynamic=False),
    ParamSpec('inputs.velocity', True, 'listen to lead/velocity (geometry_msgs/TwistStamped, ENU map)',
              dynamic=False),
    ParamSpec('inputs.odom', False, 'listen to lead/odom (nav_msgs/Odometry). Off by default: the simulated '
              'lead boat publishes its truth there', dynamic=False),
    ParamSpec('inputs.pose', True, 'listen to lead/pose (geometry_msgs/PoseStamped)', dynamic=False),
    ParamSpec('accept_unstamped', True, 'a message stamped 0 (publisher sets no stamp) is taken as measured '
              'on arrival instead of being rejected as too old'),
) + _group(LeadFilterParams, 'filter.', _FILTER_ROWS) + _group(LeadValidationParams, 'validation.',
                                                                  _VALIDATION_ROWS)


def build_lead_ingest(values: Mapping[str, object]) -> Tuple[LeadFilterParams, LeadValidationParams]:
    f = _values_for(LeadFilterParams, 'filter.', values, {'lead_timeout': 'lead_timeout'})
    v = _values_for(LeadValidationParams, 'validation.', values)
    return f, v


# ------------------------------------------------------------------ reference_generator
_RG_ROWS: Dict[str, _Row] = {
    'autostart': ('autostart', 'engaged at start (contract; simulation configs set true)', '', None, None),
    'odom_timeout': ('odom_timeout', 'craft odometry older than this: speed reference 0', 's', 0.05, 10.0),
    'lead_timeout': ('lead_timeout', 'lead state older than this: lead_lost (lead_ingest stops publishing '
                     'leash/lead after its own lead_timeout, see lead_message_timeout)', 's', 0.1, 60.0),
    'sea_timeout': ('sea_timeout', 'wave height / period / direction older than this count as unknown (calm)',
                    's', 0.5, 3600.0),
    'track_smoothing_window': ('track_smoothing_window', 'breadcrumbs are the lead estimate averaged over this '
                               'window, laid at its centre (half a window late); 0 = off', 's', 0.0, 30.0),
    'track_smoothing_window_uncertain': (None, 'smoothing window for a lead known from positions only (speed sigma '
                                         'above leash.uncertain_lead_sigma), followed further back', 's', 0.0, 30.0),
    'status_time_constant': (None, 'low-pass of the way made good toward the lead behind leash/status\'s '
                             'followable lead speed', 's', 0.0, 120.0),
    'advice_fraction': (None, 'leash/status followable lead speed = this x the way the craft makes good toward '
                        'the lead in the present sea and mode', '', 0.1, 1.0),
}
_LEASH_ROWS: Dict[str, _Row] = {
    'leash_distance': ('leash_distance', 'gap setpoint along the lead track (contract)', 'm', 5.0, 500.0),
    'leash_min': ('leash_min', 'below this gap or distance the speed reference is 0 (contract)', 'm', 1.0, 500.0),
    'leash_max': ('leash_max', 'beyond this gap: catch up at speed_max (contract)', 'm', 5.0, 1000.0),
    'speed_max': ('speed_max', 'highest speed reference (contract)', 'm/s', 0.5, 20.0),
    'k_gap': (None, 'gap correction gain', '1/s', 0.0, 5.0),
    'gap_correction_max': (None, 'saturation of the gap correction', 'm/s', 0.0, 10.0),
    'speed_rate_up': (None, 'max rise rate of the speed reference', 'm/s^2', 0.05, 10.0),
    'speed_rate_down': (None, 'max fall rate of the speed reference', 'm/s^2', 0.05, 20.0),
    'coast_time_constant': (None, 'stopping distance per unit speed by drag only', 's', 0.1, 20.0),
    'stop_margin': (None, 'extra distance kept in front of leash_min by the stopping limit', 'm', 0.0, 50.0),
    'uncertain_lead_sigma': (None, 'lead speed sigma above which the lead counts as known from positions only', 'm/s', 0.05, 5.0),
    'uncertain_lead_extra': (None, 'gap added to leash_distance for a lead known from positions only', 'm', 0.0, 30.0),
    'standoff_rate': (None, 'the gap setpoint moves to and from leash_distance + uncertain_lead_extra at most this '
                      'fast', 'm/s', 0.01, 100.0),
    'stop_speed_sigmas': (None, 'the stopping limit takes the lead this many sigmas of its speed estimate slower', '', 0.0, 5.0),
    'lead_decel_assumed': (None, 'lead braking assumed by the stopping limit', 'm/s^2', 0.1, 10.0),
    'engage_speed_sigmas': (None, 'the follow law plans with the lead this many sigmas (above engage_sigma_min) '
                            'of its speed estimate faster than estimated, while it converges', '', 0.0, 5.0),
    'engage_sigma_min': (None, 'a lead speed sigma above this is an estimate still converging (a converged '
                         'position-only lead reports about 1.1 m/s)', 'm/s', 0.0, 10.0),
    'lead_course_min_speed': (None, 'above this lead speed its course bends its arc length beyond the last '
                              'breadcrumb (circular arc)', 'm/s', 0.0, 10.0),
    'leash_min_hysteresis': (None, 'after leash_min: resume only above leash_min + this', 'm', 0.0, 20.0),
    'smoothing_time_constant': (None, 'first-order low-pass of the follow / catch-up speed (not of the stopping '
                                'limit or the leash_min rule)', 's', 0.0, 20.0),
}
_GUIDANCE_ROWS: Dict[str, _Row] = {
    'lookahead': (None, 'line-of-sight lookahead distance Delta', 'm', 1.0, 100.0),
    'ilos_gain': (None, 'integral gain sigma of integral LOS', '', 0.0, 2.0),
    'max_crab_deg': (None, 'anti-windup limit of the integral crab angle', 'deg', 0.0, 80.0),
    'pursuit_distance': (None, 'cross-track error beyond which pure pursuit is used', 'm', 1.0, 500.0),
    'pursuit_exit_distance': (None, 'back to integral LOS below this cross-track error', 'm', 0.0, 500.0),
    'max_dt': (None, 'longest integration step accepted', 's', 0.01, 5.0),
}
_TRACK_ROWS: Dict[str, _Row] = {
    'min_spacing': (None, 'minimum distance between breadcrumbs of the lead track', 'm', 0.1, 20.0),
    'max_points': (None, 'oldest breadcrumbs dropped beyond this many', '', 10, 100000),
    'prune_behind': (None, 'breadcrumbs this far behind the craft are dropped', 'm', 5.0, 1000.0),
    'search_back': (None, 'projection search window behind the last projection', 'm', 1.0, 1000.0),
    'search_ahead': (None, 'projection search window ahead of the last projection', 'm', 1.0, 1000.0),
}
_SEA_STATE_ROWS: Dict[str, _Row] = {
    'calm_max_height': (None, 'significant wave height up to this is calm', 'm', 0.0, 5.0),
    'rough_enter_height': (None, 'significant wave height above this: rough (encounter strategies)', 'm',
                           0.1, 10.0),
    'rough_exit_height': (None, 'rough until the significant wave height falls below this', 'm', 0.0, 10.0),
}
_STRATEGY_ROWS: Dict[str, _Row] = {
    'head_sea_speed': (None, 'slow speed into head and bow seas', 'm/s', 0.5, 10.0),
    'hit_window': (None, 'fraction of the encounter period after a hit with the throttle capped', '', 0.0, 0.5),
    'pre_hit_window': (None, 'fraction of the encounter period before a hit also capped', '', 0.0, 0.3),
    'hit_throttle_ratio': (None, 'throttle cap in the hit window / steady-state throttle', '', 0.0, 1.0),
    'sector_hysteresis_deg': (None, 'hysteresis on the encounter sector boundaries', 'deg', 0.0, 15.0),
    'following_phase_target': (None, 'encounter phase r held behind a crest in following / quartering seas',
                               '', 0.0, 0.999),
    'phase_gain': (None, 'phase-hold gain', '1/s', 0.0, 5.0),
    'phase_correction_max': (None, 'phase-hold speed correction limit', 'm/s', 0.0, 5.0),
    'beam_ride_speed_fraction': (None, 'beam ride-between needs a phase speed below this * speed_max', '',
                                 0.1, 1.0),
    'beam_meet_aoa_deg': (None, '|angle of attack| of the bow-on zig-zag legs in beam seas', 'deg', 120.0, 180.0),
    'quartering_max_aoa_deg': (None, "heading at most this far off the waves' travel in following/quartering seas", 'deg', 15.0, 75.0),
    'bow_meet_aoa_deg': (None, '|angle of attack| held in bow seas', 'deg', 150.0, 180.0),
    'turn_rate_efficiency': (None, 'achieved / Nomoto maximum yaw rate, for turn-time estimates', '', 0.1, 1.0),
    'turn_settle_time': (None, 'added to each estimated turn time', 's', 0.0, 5.0),
    'turn_margin': (None, 'start a turn to meet a wave this much earlier than estimated', 's', 0.0, 10.0),
    'min_way_fraction': (None, 'share of the encounter period left to make way (turn-to-meet feasibility)', '',
                         0.0, 0.9),
    'phase_timeout': (None, 'a wave phase older than this is unknown', 's', 0.1, 60.0),
}
REFERENCE_GENERATOR_PARAMS: Tuple[ParamSpec, ...] = datum_specs() + (
    _node_rate(20.0, 'reference'),
    ParamSpec('lead_message_timeout', 0.5, 'no leash/lead message for this long: lead_lost (lead_ingest stops '
              'publishing while the lead is lost)', 's', min=0.05, max=60.0),
    ParamSpec('steer_limit_deg', 24.0, 'nozzle angle limit, for the turn-time estimates of the sea strategies',
              'deg', min=1.0, max=45.0),
    ParamSpec('status_period', 1.0, 'leash/status period (also published when the leash starts or stops holding)',
              's', min=0.05, max=60.0),
) + _group(ReferenceGeneratorParams, '', _RG_ROWS) \
  + _group(LeashParams, 'leash.', _LEASH_ROWS) \
  + _group(GuidanceParams, 'guidance.', _GUIDANCE_ROWS) \
  + _group(BreadcrumbParams, 'track.', _TRACK_ROWS) \
  + _group(SeaStateParams, 'sea_state.', _SEA_STATE_ROWS) \
  + _group(SeaStrategyParams, 'strategy.', _STRATEGY_ROWS, skip=('speed_max', 'steer_limit_deg'))


def build_reference_generator(values: Mapping[str, object]) -> ReferenceGeneratorParams:
    leash = _values_for(LeashParams, 'leash.', values, {k: k for k in
                                                         ('leash_distance', 'leash_min', 'leash_max', 'speed_max')})
    if not leash.leash_min < leash.leash_distance < leash.leash_max:
        raise CrossParameterError(('leash_min', 'leash_distance', 'leash_max'),
                                  f'leash_min < leash_distance < leash_max is required, got '
                                  f'{leash.leash_min} / {leash.leash_distance} / {leash.leash_max} m')
    sea = _values_for(SeaStateParams, 'sea_state.', values)
    if sea.rough_exit_height > sea.rough_enter_height:
        raise CrossParameterError(('sea_state.rough_exit_height', 'sea_state.rough_enter_height'),
                                  f'sea_state.rough_exit_height ({sea.rough_exit_height} m) must not exceed '
                                  f'sea_state.rough_enter_height ({sea.rough_enter_height} m)')
    guidance = _values_for(GuidanceParams, 'guidance.', values)
    if guidance.pursuit_exit_distance > guidance.pursuit_distance:
        raise CrossParameterError(('guidance.pursuit_exit_distance', 'guidance.pursuit_distance'),
                                  f'guidance.pursuit_exit_distance ({guidance.pursuit_exit_distance} m) must not '
                                  f'exceed guidance.pursuit_distance ({guidance.pursuit_distance} m)')
    strategy = _values_for(SeaStrategyParams, 'strategy.', values,
                           {'speed_max': 'speed_max', 'steer_limit_deg': 'steer_limit_deg'})
    track = _values_for(BreadcrumbParams, 'track.', values)
    return _values_for(ReferenceGeneratorParams, '', values, leash=leash, guidance=guidance, track=track,
                       sea_state=sea, strategy=strategy)


# ------------------------------------------------------------------ surge_controller
_SURGE_ROWS: Dict[str, _Row] = {
    'gains_mode': (None, "'scheduled': pole placement (eq. 87-88) on Table 5, scheduled on surge speed; "
                   "'tuned': kp_tuned / ki_tuned", '', tuple(m.value for m in GainsMode), None),
    'zeta': (None, 'closed-loop damping for pole placement', '', 0.3, 3.0),
    'omega_b': (None, 'closed-loop bandwidth for pole placement (eq. 86)', 'rad/s', 0.1, 20.0),
    'kp_tuned': (None, "Kp when gains_mode is 'tuned'", '1/(m/s)', 0.0, 10.0),
    'ki_tuned': (None, "Ki when gains_mode is 'tuned'", '1/m', 0.0, 10.0),
    'feedforward': (None, 'add the Table 5 steady-state throttle of the speed reference', '', None, None),
    'integral_limit': (None, 'max |Ki * integral|', 'throttle fraction', 0.0, 1.0),
    'throttle_max': (None, 'upper throttle bound', 'fraction of full', 0.0, 1.0),
    'turn_boost_max': (None, 'extra throttle at a large heading error (thesis 6.3.5)', 'fraction of full',
                       0.0, 1.0),
    'turn_boost_start_deg': (None, 'heading error where the turn boost starts', 'deg', 0.0, 180.0),
    'turn_boost_full_deg': (None, 'heading error of the full turn boost', 'deg', 0.0, 180.0),
    'landing_overshoot_max': (None, 'throttle cap after the jet lands, fraction above the pre-lift throttle', '',
                              0.0, 1.0),
    'landing_recovery_time': (None, 'longest the landing cap is held before it starts to rise', 's', 0.0, 60.0),
    'landing_cap_rate': (None, 'rise rate of the landing cap after landing_recovery_time', '1/s', 0.001, 10.0),
    'vent_hold_max': (None, 'jet out of the water longer than this: throttle 0 (capsized, beached or a stuck sensor)', 's', 0.5, 30.0),
    'boost_full_speed': (None, 'speed reference from which the turn-boost throttle floor applies in full', 'm/s', 0.1, 10.0),
    'throttle_limit_timeout': (None, 'a pwc/ref/throttle_limit older than this is ignored', 's', 0.05, 10.0),
    'stale_timeout': ('cmd_timeout', 'odometry or speed reference older than this: throttle 0', 's', 0.05, 10.0),
    'max_dt': (None, 'longest integration step accepted', 's', 0.001, 1.0),
}
SURGE_CONTROLLER_PARAMS: Tuple[ParamSpec, ...] = datum_specs() + (
    _node_rate(20.0, 'pwc/cmd/throttle'),
) + _group(SurgeControllerParams, '', _SURGE_ROWS)


def build_surge_controller(values: Mapping[str, object]) -> SurgeControllerParams:
    return _values_for(SurgeControllerParams, '', values, {'stale_timeout': 'cmd_timeout'})


# ------------------------------------------------------------------ heading_controller
_HEADING_ROWS: Dict[str, _Row] = {
    'steer_limit_deg': ('steer_limit_deg', 'nozzle angle limit; pwc/cmd/steer never goes beyond it (contract)',
                        'deg', 1.0, 45.0),
    'gains_mode': (None, "'scheduled': pole placement (eq. 83-86) on Table 4, scheduled on surge speed; "
                   "'tuned': kp_tuned / ki_tuned / kd_tuned", '', tuple(m.value for m in GainsMode), None),
    'zeta': (None, 'closed-loop damping for pole placement', '', 0.3, 3.0),
    'omega_b': (None, 'closed-loop bandwidth for pole placement (eq. 86)', 'rad/s', 0.1, 20.0),
    'kp_scale': (None, 'multiplier on the scheduled Kp', '', 0.0, 10.0),
    'ki_scale': (None, 'multiplier on the scheduled Ki', '', 0.0, 10.0),
    'kd_scale': (None, 'multiplier on the scheduled Kd', '', 0.0, 10.0),
    'kp_tuned': (None, "Kp when gains_mode is 'tuned' (Table 6)", 'rad/rad', 0.0, 100.0),
    'ki_tuned': (None, "Ki when gains_mode is 'tuned'", 'rad/(rad s)', 0.0, 100.0),
    'kd_tuned': (None, "Kd (on the measured yaw rate) when gains_mode is 'tuned'", 'rad/(rad/s)', 0.0, 100.0),
    'integral_zone_deg': (None, 'integrate only while |heading error| is below this', 'deg', 0.0, 180.0),
    'integral_limit': (None, 'max |Ki * integral|', 'rad', 0.0, 0.8),
    'stale_timeout': ('cmd_timeout', 'odometry or heading reference older than this: steer 0', 's', 0.05, 10.0),
    'max_dt': (None, 'longest integration step accepted', 's', 0.001, 1.0),
    'authority_scheduling': (None, 'divide the gains by the steering authority, throttle / Table 5 throttle at '
                             'the speed (pwc/cmd/throttle; a jet steers by its momentum)', '', None, None),
    'authority_ratio_min': (None, 'lower clamp of the steering-authority ratio', '', 0.05, 1.0),
    'authority_ratio_max': (None, 'upper clamp of the steering-authority ratio', '', 1.0, 50.0),
    'max_lateral_accel': (None, 'nozzle limited so a steady turn stays below this u r (heel in turns)', 'm/s^2',
                          0.5, 50.0),
}
HEADING_CONTROLLER_PARAMS: Tuple[ParamSpec, ...] = datum_specs() + (
    _node_rate(20.0, 'pwc/cmd/steer'),
) + _group(HeadingControllerParams, '', _HEADING_ROWS)


def build_heading_controller(values: Mapping[str, object]) -> HeadingControllerParams:
    return _values_for(HeadingControllerParams, '', values, {'stale_timeout': 'cmd_timeout'})



# ------------------------------------------------------------------ sea_state_estimator
_ESTIMATOR_ROWS: Dict[str, _Row] = {
    'window': (None, 'analysis window of the spectra (the last this many seconds of valid IMU samples)', 's',
               30.0, 600.0),
    'min_window': (None, 'no estimate before this much valid data', 's', 10.0, 600.0),
    'segment': (None, 'Welch segment length (frequency resolution 1 / segment)', 's', 5.0, 300.0),
    'update_period': (None, 'spectra recomputed every', 's', 0.1, 30.0),
    'analysis_rate': (None, 'sample rate after anti-alias decimation', 'Hz', 1.0, 50.0),
    'low_cut': (None, 'lowest encounter frequency integrated (accelerometer noise / omega^4 below it)', 'Hz',
                0.005, 0.5),
    'high_cut': (None, 'highest encounter frequency integrated', 'Hz', 0.2, 2.5),
    'height_sigma_max_lag': (None, "the heave autocorrelation is summed for wave_height_sigma up to this fraction "
                             'of the record (Bendat & Piersol 8.2.2; fitted on Gaussian seas)', '', 0.1, 1.0),
    'heave_natural_frequency': (None, "craft's heave resonance sqrt(rho g A_wp / (m + A33)) (the plant's: "
                                "49,985 N/m over 1,373 kg)", 'rad/s', 1.0, 100.0),
    'heave_damping_ratio': (None, 'damping ratio of the heave resonance B33 / (2 sqrt(rho g A_wp (m + A33)))', '',
                            0.0, 2.0),
    'heave_wave_inertia_ratio': (None, "share (A33 + m_w) / (m + A33) of the craft's heave inertia that the sea "
                                 'supplies on the water acceleration (added mass, Froude-Krylov inertia; 1: the '
                                 'craft heaves with the surface)', '', 0.0, 1.5),
    'peak_band': (None, 'half-width of the peak region for direction and wavenumber, fraction of the peak', '',
                  0.05, 1.0),
    'calm_height': (None, 'below this Hs no period or direction is published (calm water)', 'm', 0.0, 2.0),
    'ambiguity_ratio': (None, 'runner-up Doppler candidate within this wavenumber factor: ambiguous', '', 1.0,
                        5.0),
    'phase_cycles': (None, 'encounter periods the phase tracker fits', '', 2.0, 20.0),
    'phase_max_residual': (None, 'rms cycle-phase residual above which the sea is too irregular for a phase',
                           'rad', 0.01, 3.0),
    'phase_max_envelope_cv': (None, 'envelope std / mean above which the sea is too irregular for a phase', '',
                              0.01, 2.0),
    'phase_min_acceleration': (None, 'fundamental heave acceleration below which the sea is too calm for a '
                               'phase (20 x the Ellipse2-D accelerometer noise in the tracker band)', 'm/s^2',
                               0.0, 5.0),
    'phase_low_cut': (None, 'lowest encounter frequency the phase tracker locks to', 'Hz', 0.01, 1.0),
    'phase_harmonics': (None, 'harmonics summed to find the encounter fundamental', '', 1, 8),
    'hit_lead': (None, 'a hit starts this fraction of the encounter period before the peak upward load the '
                 'tracker locks to (thesis sec. 5.4.3: the hit window is the first 0.1 of the period)', '', 0.0,
                 0.5),
    'pulse_search': (None, 'span of IMU samples the pulse-onset tracker searches (7 periods at phase_low_cut: '
                     'the chain of pulse_cycles + 1 onsets and room for the period search)', 's', 10.0, 600.0),
    'pulse_cycles': (None, 'encounter periods the pulse-onset chain fits (pulse_cycles + 1 onsets): a pulse sea '
                     'is read after the onset of hit pulse_cycles + 1', '', 2, 20),
    'pulse_threshold': (None, 'candidate onset: a two-sample jump of a_up at least this fraction of the largest',
                        '', 0.1, 1.0),
    'pulse_lag_ratio': (None, 'encounter period: the shortest lag whose onset autocorrelation is within this '
                        'fraction of the largest', '', 0.3, 1.0),
    'pulse_max_residual': (None, 'rms residual of the onsets from the fitted line above which the pulse train is '
                           'irregular (0.2 of the 0.1-period tolerance of a hit)', 'period', 0.001, 0.5),
    'pulse_max_height_cv': (None, 'onset jump std / mean above which the pulse train is irregular', '', 0.01, 2.0),
    'pulse_min_sharpness': (None, 'an onset is a step: its jump over the rms jerk within 0.3 s around it (a '
                            'sine gives ~2)', '', 1.0, 100.0),
    'pulse_min_jump': (None, 'smallest onset step of a_up (13 x the Ellipse2-D two-sample noise at 50 Hz, 3.9e-3 m/s^2)', 'm/s^2',
                       0.0, 10.0),
    'pulse_fit_span': (None, 'half-span of the least-squares step fits at each pulse onset (pulse measurement '
                       'model; under a tenth of the shortest encounter period tracked)', 's', 0.04, 0.5),
    'craft_mass': (None, 'craft mass m of the pulse measurement model (thesis Table 2, eq. 24)', 'kg', 50.0,
                   2000.0),
    'craft_heave_added_mass': (None, 'heave added mass A_33 of the pulse measurement model (strip theory, as '
                               'the plant: docs/plant.md)', 'kg', 0.0, 5000.0),
    'craft_gm_t': (None, 'transverse metacentric height GM_T of the pulse measurement model (eq. 43)', 'm', 0.05,
                   5.0),
    'craft_gm_l': (None, 'longitudinal metacentric height GM_L of the pulse measurement model (eq. 44)', 'm', 0.1,
                   50.0),
    'craft_roll_inertia': (None, "roll inertia with added inertia I_44' = I_xx + A_44 (eq. 20-23, strip theory "
                           "K_pdot)", 'kg m^2', 1.0, 2000.0),
    'craft_pitch_inertia': (None, "pitch inertia with added inertia I_55' = I_yy + A_55 (eq. 20-23, strip "
                            "theory M_qdot)", 'kg m^2', 1.0, 5000.0),
    'pulse_lever': (None, "lever l from the CG to where the pulse's vertical force acts (thesis sec. 3.3, 5.4.3)",
                    'm', 0.01, 3.0),
    'attitude_correction': (None, "undo the craft's roll and pitch response before the direction (the "
                            "hull's lateral force below G, the Munk moment at speed; "
                            'docs/sea_state_estimator.md)', '', None, None),
    'craft_surge_added_mass': (None, 'surge added mass A_11 = -X_udot of the attitude response (strip '
                               'theory, docs/plant.md)', 'kg', 0.0, 2000.0),
    'craft_sway_added_mass': (None, 'sway added mass A_22 = -Y_vdot of the attitude response (strip theory, '
                              'docs/plant.md)', 'kg', 0.0, 5000.0),
    'craft_sway_damping': (None, 'linear sway damping D_v of the attitude response (docs/plant.md)', 'N s/m',
                           0.0, 50000.0),
    'craft_lateral_force_depth': (None, "depth z_h below G of the hull's lateral force (KG - T/2; "
                                  'docs/plant.md "Heel in turns")', 'm', 0.0, 2.0),
    'craft_roll_damping': (None, 'linear roll damping B_44 of the attitude response (docs/plant.md)',
                           'N m s/rad', 0.0, 5000.0),
    'craft_pitch_damping': (None, 'linear pitch damping B_55 of the attitude response (docs/plant.md)',
                            'N m s/rad', 0.0, 20000.0),
    'craft_pitch_wave_inertia': (None, 'pitch inertia A_55 + J_w the sea supplies on the slope acceleration '
                                 '(added inertia, Froude-Krylov inertia) in the attitude response', 'kg m^2', 0.0,
                                 5000.0),
    'craft_munk_mass': (None, 'A_11 - A_33 of a Munk moment on the absolute heave velocity (0: the plant\'s acts '
                        'on the heave relative to the water)', 'kg', -5000.0, 5000.0),
    'phase_max_age': (None, 'phase extrapolated at most this long past the last IMU sample', 's', 0.1, 30.0),
    'max_gap': (None, 'a larger gap between IMU samples restarts the analysis window', 's', 0.05, 10.0),
    'hold_time': (None, 'estimate held this long after the IMU stops, then stale (nothing published)', 's',
                  0.5, 120.0),
    'max_specific_force': (None, 'IMU sample out of range above this (Ellipse2 range 16 g)', 'm/s^2', 10.0,
                           1000.0),
    'max_angular_rate': (None, 'IMU sample out of range above this (Ellipse2 range 450 deg/s)', 'rad/s', 0.5,
                         50.0),
    'max_tilt': (None, 'up axis further than this from the vertical: not riding the surface (capsize, broach); '
                 'counted as imu_off_surface, its slopes dropped, its heave kept (steepest wave slope 30 deg, the '
                 'hull\'s GZ peaks at 32 deg)', 'rad', 0.35, 1.4),
    'off_surface_margin': (None, 'slopes also dropped this long before and after a sample past max_tilt (the '
                           'heel\'s build-up and decay: the roll natural period 1.26 s)', 's', 0.0, 10.0),
    'g': (None, 'gravity', 'm/s^2', 9.7, 9.9),
}
SEA_STATE_ESTIMATOR_PARAMS: Tuple[ParamSpec, ...] = datum_specs() + (
    ParamSpec('publish_rate', 10.0, 'sea/wave_phase rate (and the check of the other sea/* topics) on the node '
              'clock', 'Hz', min=0.5, max=100.0, dynamic=False),
    ParamSpec('sea_publish_period', 1.0, 'sea/wave_height, period, direction republished every', 's', min=0.1,
              max=30.0, dynamic=False),
) + _group(SeaEstimatorParams, 'estimator.', _ESTIMATOR_ROWS, dynamic=False)


def build_sea_state_estimator(values: Mapping[str, object]) -> SeaEstimatorParams:
    p = _values_for(SeaEstimatorParams, 'estimator.', values)
    if p.min_window > p.window:
        raise ParameterError('estimator.min_window', 'must not exceed estimator.window')
    if p.low_cut >= p.high_cut:
        raise ParameterError('estimator.low_cut', 'must be below estimator.high_cut')
    return p


def uncovered_fields() -> Dict[str, Tuple[str, ...]]:
    """Dataclass fields that only have a fallback spec (no documented range yet): for the tests."""
    out = {}
    for cls, rows, skip in ((LeadFilterParams, _FILTER_ROWS, ()), (LeadValidationParams, _VALIDATION_ROWS, ()),
                            (ReferenceGeneratorParams, _RG_ROWS, ()), (LeashParams, _LEASH_ROWS, ()),
                            (GuidanceParams, _GUIDANCE_ROWS, ()), (BreadcrumbParams, _TRACK_ROWS, ()),
                            (SeaStateParams, _SEA_STATE_ROWS, ()),
                            (SeaStrategyParams, _STRATEGY_ROWS, ('speed_max', 'steer_limit_deg')),
                            (SurgeControllerParams, _SURGE_ROWS, ()), (HeadingControllerParams, _HEADING_ROWS, ()),
                            (SeaEstimatorParams, _ESTIMATOR_ROWS, ())):
        d = cls()
        missing = tuple(f.name for f in dataclasses.fields(cls)
                        if f.name not in rows and f.name not in skip and not dataclasses.is_dataclass(getattr(d, f.name)))
        if missing:
            out[cls.__name__] = missing
    return out


# ------------------------------------------------------------------ lead_wire
LEAD_WIRE_PARAMS = datum_specs() + (
    ParamSpec('url', 'udp:127.0.0.1:10110', 'where the lead boat\'s lines come from: udp:HOST:PORT (listen), '
              'tcp:HOST:PORT (connect), serial:DEVICE[:BAUD]', check=check_url, dynamic=False),
    ParamSpec('format', 'auto', 'line format accepted', choices=tuple(f.value for f in WireFormat),
              dynamic=False),
    ParamSpec('require_checksum', True, 'refuse NMEA sentences without a *hh checksum', dynamic=False),
    ParamSpec('uere', 3.0, 'user equivalent range error: fix 1-sigma = GGA HDOP x uere', 'm', min=0.1,
              max=100.0, dynamic=False),
    ParamSpec('position_sigma', 2.5, 'fix 1-sigma when the line has no HDOP (RMC, Chalmers line)', 'm',
              min=0.1, max=1000.0, dynamic=False),
    ParamSpec('latency', 0.0, 'delay from the lead\'s measurement to receipt, subtracted from the stamp', 's',
              min=0.0, max=5.0, dynamic=False),
    ParamSpec('sentence_hold', 3.0, 'a GGA (fix) or RMC (velocity) this recent suppresses the same epoch\'s '
              'RMC fix / VTG velocity', 's', min=0.0, max=60.0, dynamic=False),
    ParamSpec('partial_timeout', 0.25, 'a line without its end is complete after this long without bytes',
              's', min=0.01, max=5.0, dynamic=False),
    ParamSpec('reconnect_period', 1.0, 'wait between attempts to open the socket or port', 's', min=0.1,
              max=60.0, dynamic=False),
    ParamSpec('send_status', True, 'write leash/status back to the lead boat over the same link as $PPWCS',
              dynamic=False),
    ParamSpec('fix_timeout', 3.0, 'no fix for this long -> diagnostics WARN', 's', min=0.1, max=600.0,
              dynamic=False),
    ParamSpec('max_lines_per_datagram', 16, 'lines of one UDP datagram looked at (a receiver epoch is 2-6); '
              'the rest are counted and dropped', min=1, max=1000, dynamic=False),
    ParamSpec('auth_key_file', '', 'file of the 32-byte key shared with the lead boat\'s signer (mode 0600); '
              'empty = lines are not authenticated (diagnostics WARN)', dynamic=False),
    ParamSpec('auth_max_age', 2.0, 'a signed line whose sender time is older than this (UTC) is refused as stale',
              's', min=0.1, max=60.0, dynamic=False),
    ParamSpec('auth_max_ahead', 0.5, 'a signed line whose sender time is this far ahead of ours is refused', 's',
              min=0.0, max=60.0, dynamic=False),
    ParamSpec('drift_check', True, 'check fixes against the track integrated from the reported velocity',
              dynamic=False),
    ParamSpec('drift_time_constant', 30.0, 'pull of the drift track toward consistent fixes; the slowest drift '
              'flagged is drift_flag_sigma x residual sigma / this', 's', min=1.0, max=600.0, dynamic=False),
    ParamSpec('drift_track_sigma', 1.0, 'slow genuine disagreement of integrated velocity and fixes (1-sigma)',
              'm', min=0.0, max=100.0, dynamic=False),
    ParamSpec('drift_flag_sigma', 4.0, 'residual / its sigma above which a fix is flagged', min=1.0, max=100.0,
              dynamic=False),
    ParamSpec('drift_reject_sigma', 6.0, 'residual / its sigma above which a fix is rejected (>= drift_flag_sigma)',
              min=1.0, max=100.0, dynamic=False),
    ParamSpec('drift_velocity_timeout', 3.0, 'a reported velocity older than this no longer carries the drift '
              'track (check inactive)', 's', min=0.1, max=60.0, dynamic=False),
    ParamSpec('drift_sigma_cap', 4.0, 'the largest fix sigma the drift check believes (a spoofer could claim a '
              'poor HDOP to widen its own gate)', 'm', min=0.5, max=100.0, dynamic=False),
    ParamSpec('drift_reanchor_time', 20.0, 'after this long with only rejected fixes the drift track re-anchors '
              'on the newest fix', 's', min=1.0, max=3600.0, dynamic=False),
)


def build_lead_wire(values: Mapping[str, object]) -> AdaptorConfig:
    """The line adaptor's configuration (its drift check's included) from lead_wire's values."""
    p = values
    if p['drift_reject_sigma'] < p['drift_flag_sigma']:
        raise ParameterError('drift_reject_sigma', 'must be >= drift_flag_sigma')
    drift = DriftCheckConfig(
        enabled=p['drift_check'], time_constant=p['drift_time_constant'], track_sigma=p['drift_track_sigma'],
        flag_sigma=p['drift_flag_sigma'], reject_sigma=p['drift_reject_sigma'],
        velocity_timeout=p['drift_velocity_timeout'], reanchor_time=p['drift_reanchor_time'],
        sigma_cap=p['drift_sigma_cap'])
    return AdaptorConfig(
        wire_format=WireFormat(p['format']), require_checksum=p['require_checksum'], uere=p['uere'],
        position_sigma=p['position_sigma'], latency=p['latency'], sentence_hold=p['sentence_hold'],
        drift=drift)


# ------------------------------------------------------------------ config files
NODE_PARAMS = {
    'lead_ingest': LEAD_INGEST_PARAMS,
    'reference_generator': REFERENCE_GENERATOR_PARAMS,
    'surge_controller': SURGE_CONTROLLER_PARAMS,
    'heading_controller': HEADING_CONTROLLER_PARAMS,
    'sea_state_estimator': SEA_STATE_ESTIMATOR_PARAMS,
}


def _yaml_scalar(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return v if v.isidentifier() and v not in ('true', 'false', 'null', 'yes', 'no', 'on', 'off') else repr(v)
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_yaml_scalar(x) for x in v) + ']'
    return str(v)


def config_yaml(node: str) -> str:
    """config/<node>.yaml: every parameter at its default, dotted names nested, with unit comments."""
    lines = [f'# pwc_autopilot_ros {node}: every parameter at its default.',
             '# Generated from pwc_autopilot_ros/parameters.py: python -m pwc_autopilot_ros.parameters',
             '/**:', '  ros__parameters:']
    opened = []
    for s in NODE_PARAMS[node]:
        *groups, leaf = s.name.split('.')
        common = 0
        while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
            common += 1
        opened = opened[:common]
        for g in groups[common:]:
            lines.append('    ' + '  ' * len(opened) + f'{g}:')
            opened.append(g)
        unit = f'  # [{s.unit}]' if s.unit else ''
        lines.append('    ' + '  ' * len(groups) + f'{leaf}: {_yaml_scalar(s.default)}{unit}')
    return '\n'.join(lines) + '\n'


if __name__ == '__main__':   # rewrite the autopilot config files (run from the repository root)
    import os
    import sys
    folder = sys.argv[1] if len(sys.argv) > 1 else 'config'
    for _node in NODE_PARAMS:
        with open(os.path.join(folder, f'{_node}.yaml'), 'w') as fh:
            fh.write(config_yaml(_node))
        print(os.path.join(folder, f'{_node}.yaml'))
