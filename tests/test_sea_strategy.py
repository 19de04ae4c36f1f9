"""Sea state hysteresis, sector classification, and the rough-water strategies' choices."""
import math

import pytest

from pwc_autopilot_ros.control.pole_placement import steady_state_throttle
from pwc_autopilot_ros.sea.state_classifier import SeaState, SeaStateClassifier
from pwc_autopilot_ros.sea.strategy import RoughOption, SeaStrategy, WaveInfo
from pwc_msgs_py.encounter import EncounterSector, encounter_frequency, phase_speed
from pwc_msgs_py.frames import heading_error, wrap_angle
from pwc_msgs_py.topics import SeaMode

D = math.radians


def test_sea_state_rough_above_09_with_hysteresis_down_to_06():
    c = SeaStateClassifier()
    assert c.update(0.1) is SeaState.CALM
    assert c.update(0.5) is SeaState.CHOPPY
    assert c.update(0.9) is SeaState.CHOPPY
    assert c.update(0.91) is SeaState.ROUGH
    assert c.update(0.7) is SeaState.ROUGH
    assert c.update(0.6) is SeaState.ROUGH
    assert c.update(0.59) is SeaState.CHOPPY
    assert c.update(None) is SeaState.CALM


@pytest.mark.parametrize('deg,sector', [
    (0, EncounterSector.FOLLOWING), (14.9, EncounterSector.FOLLOWING), (15, EncounterSector.QUARTERING),
    (74.9, EncounterSector.QUARTERING), (75, EncounterSector.BEAM), (119.9, EncounterSector.BEAM),
    (120, EncounterSector.BOW), (149.9, EncounterSector.BOW), (150, EncounterSector.HEAD),
    (160, EncounterSector.HEAD), (180, EncounterSector.HEAD), (-90, EncounterSector.BEAM),
    (-179.9, EncounterSector.HEAD), (-20, EncounterSector.QUARTERING),
])
def test_sector_classification_at_boundaries_both_sides(deg, sector):
    assert SeaStrategy().classify(D(deg)) is sector


def test_sector_hysteresis():
    s = SeaStrategy()
    assert s.classify(D(70)) is EncounterSector.QUARTERING
    assert s.classify(D(77)) is EncounterSector.QUARTERING       # within 5 deg of the boundary
    assert s.classify(D(81)) is EncounterSector.BEAM


def _step(s, wave_dir, period, phase=0.5, cap=5.0, surge=5.0, t=0.0):
    # craft at origin, target 100 m east: line heading 0
    return s.step(t, 0.0, 0.0, 0.0, surge, 100.0, 0.0, WaveInfo(wave_dir, period, phase, t), cap)


def test_head_sea_slow_and_throttle_limited_only_in_the_hit_window():
    s = SeaStrategy()
    between = _step(s, math.pi, 6.0, phase=0.5)
    hit = _step(s, math.pi, 6.0, phase=0.05)
    assert between.mode is SeaMode.HEAD and between.heading_ref == pytest.approx(0.0)
    assert between.speed_ref == pytest.approx(3.0) and between.throttle_limit is None
    assert hit.throttle_limit is not None
    assert hit.throttle_limit <= 0.3 * steady_state_throttle(between.speed_ref)
    assert _step(s, math.pi, 6.0, phase=0.98).throttle_limit is not None    # just before the hit too


def test_following_sea_rides_at_phase_speed_when_reachable_else_minimises_crossings():
    s = SeaStrategy()
    out = _step(s, 0.0, 3.0, phase=0.15, cap=6.0)
    assert out.option is RoughOption.PHASE_LOCK
    assert out.speed_ref == pytest.approx(phase_speed(3.0), abs=0.01)       # g T / 2 pi = 4.68 m/s
    assert phase_speed(3.0) == pytest.approx(9.81 * 3.0 / (2 * math.pi))
    behind = _step(SeaStrategy(), 0.0, 3.0, phase=0.4, cap=6.0)
    assert behind.speed_ref > out.speed_ref                                  # fell back: speed up
    out = _step(SeaStrategy(), 0.0, 6.0, cap=6.0)                            # c = 9.4 m/s > 6
    assert out.option is RoughOption.MIN_CROSSINGS and out.speed_ref == pytest.approx(6.0)
    assert _step(SeaStrategy(), 0.0, 6.0, cap=4.0).speed_ref == pytest.approx(4.0)   # leash bound


def test_beam_sea_options_by_feasibility():
    s = SeaStrategy()
    wave_dir = D(90)          # waves travel north, target east: beam
    short = _step(s, wave_dir, 3.0)
    assert short.mode is SeaMode.BEAM and short.option is RoughOption.RIDE_BETWEEN
    gamma = wrap_angle(wave_dir - short.heading_ref)
    assert math.cos(gamma) * 0.9 * 6.0 == pytest.approx(phase_speed(3.0), abs=0.01)   # eq. 92: U cos g = c
    for period in (6.0, 8.0):          # the thesis's failing cases
        s = SeaStrategy()
        assert not s.beam_turn_to_meet_feasible(5.0, period, D(90))
        out = _step(s, wave_dir, period)
        assert out.option is RoughOption.BEAM_BOW_ON
        g = abs(math.degrees(wrap_angle(wave_dir - out.heading_ref)))
        assert g == pytest.approx(145.0)                   # met on the bow, not the beam
        assert math.cos(out.heading_ref) > 0.5             # still making way toward the target (east)
    assert SeaStrategy().beam_turn_to_meet_feasible(5.0, 14.0, D(90))


def test_bow_sea_turned_to_head_on_side_of_target():
    wave_dir = D(180 + 45)    # line heading 0, gamma = -135 deg: bow
    out = _step(SeaStrategy(), wave_dir, 6.0)
    assert out.mode is SeaMode.BOW
    assert abs(math.degrees(wrap_angle(wave_dir - out.heading_ref))) == pytest.approx(160.0)
    assert abs(out.heading_ref) < D(45)


def test_turn_to_meet_is_head_on_at_every_hit_on_a_long_period_beam_sea():
    """Kinematic craft with a 2 s 90-deg turn: the phase runs at the encounter rate of the actual
    heading; at each hit the craft must be within the head sector."""
    s = SeaStrategy()
    period, beta, u, dt = 14.0, D(90), 5.0, 0.02
    psi, r, t = 0.0, 0.3, 0.0
    hits, cruise_time = [], 0.0
    while t < 60.0:
        out = s.step(t, 0.0, 0.0, psi, u, 1000.0, 0.0, WaveInfo(beta, period, r, t), 5.0)
        psi = wrap_angle(psi + max(min(heading_error(out.heading_ref, psi), 0.8 * dt), -0.8 * dt))
        gamma = wrap_angle(beta - psi)
        r_new = r + encounter_frequency(u, period, gamma) / (2 * math.pi) * dt
        if r_new >= 1.0:
            hits.append(abs(math.degrees(gamma)))
        r = r_new % 1.0
        cruise_time += dt if out.option is RoughOption.TURN_TO_MEET_CRUISE else 0.0
        t += dt
    assert len(hits) >= 3
    assert all(h >= 150.0 for h in hits)
    assert cruise_time > 10.0                 # and it makes way between the hits


def test_zigzag_leg_change_through_the_beam_waits_until_it_can_finish_before_the_next_hit():
    """Quartering leg -> bow-on leg crosses the beam sector (75-120 deg): a hit during that turn is a
    beam hit. Just before a hit the turn is held back (the quartering heading kept); just after one it
    starts, and once started it goes on whatever the phase."""
    s = SeaStrategy()
    wave_dir, period = D(90), 8.0                 # waves travel north
    yaw = D(27)                                   # on the quartering leg: 63 deg off the waves' travel

    def step(target, phase):
        return s.step(0.0, 0.0, 0.0, yaw, 5.0, *target, WaveInfo(wave_dir, period, phase, 0.0), 5.0)

    leg = step((100.0 * math.cos(D(30)), 100.0 * math.sin(D(30))), 0.5)      # target 30 deg: quartering
    assert leg.mode is SeaMode.QUARTERING
    east = (100.0, 0.0)                                                         # target east: beam
    held = step(east, 0.8)                        # 0.2 of a ~9.8 s encounter left: no time for 82 deg
    assert held.mode is SeaMode.BEAM and s.holding_turn
    assert held.heading_ref == pytest.approx(leg.heading_ref)
    assert abs(math.degrees(wrap_angle(wave_dir - held.heading_ref))) < 75.0   # not in the beam sector
    turn = step(east, 0.05)                       # just after the hit: the whole period ahead
    assert not s.holding_turn
    assert abs(math.degrees(wrap_angle(wave_dir - turn.heading_ref))) == pytest.approx(145.0)
    again = step(east, 0.9)                       # committed: not stopped half-way
    assert not s.holding_turn and again.heading_ref == pytest.approx(turn.heading_ref)
