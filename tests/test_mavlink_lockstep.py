"""Lockstep across the MAVLink link, without ROS (docs/lockstep.md, "The simulated MAVLink craft").

The bridge's I/O thread (bridge_core.LinkThread in its lockstep mode, on a real thread) and the
simulated craft (world/vehicle_link.VehicleLoop.step_to, as the clock master mavlink_vehicle runs
it) talk over a real UDP socket on 127.0.0.1; the test plays the rest of a lockstep round: the
controllers' commands and the tick go into the bridge's inbox, as the node's participant puts
them, and the craft steps to the next tick once the bridge says it is done with this one.

- The RC override the bridge sent at tick k, computed from the commands delivered at tick k,
  is in the craft's socket when it steps from tick k, without any wait: the craft applies the
  throttle of every tick's command one tick later, each exactly once.
- Every pwc/odom the bridge publishes is stamped with a tick and carries the craft's state at
  that tick (the telemetry the craft sent before the tick).
- Two runs give the same overrides and the same odometry, digit for digit: nothing depends on
  when the threads happen to run.
"""
import os

os.environ['MAVLINK20'] = '1'

import socket  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402

from pwc_msgs_py.params import datum_specs  # noqa: E402

from pwc_autopilot_ros.mavlink.bridge_core import PARAMS as BRIDGE_PARAMS, LinkThread, command_config  # noqa: E402
from pwc_autopilot_ros.mavlink.commands import throttle_pwm  # noqa: E402
from pwc_sim_ros.evaluation.mission_runner import _free_udp_port  # noqa: E402
from pwc_sim_ros.physics.plant_setup import PLANT_MODEL_SPECS, SimulatedCraft  # noqa: E402
from pwc_sim_ros.world.mavlink_vehicle import SimulatedRover  # noqa: E402
from pwc_sim_ros.world.sim_time import SIM_TIME_SPECS, SimulatedTime  # noqa: E402
from pwc_sim_ros.world.vehicle_link import (VEHICLE_SPECS, VehicleLoop, drain_connection,  # noqa: E402
                                            open_connection, vehicle_setup)

TICK_NS = 20_000_000        # the bridge's 50 Hz command period, the tick of a --via-mavlink run
TICKS = 150                 # 3 s simulated


class _Log:
    def info(self, m):
        pass

    warning = error = info


def throttle_at(k: int) -> float:
    """The controllers' throttle command at tick k: a new value every tick."""
    return 0.3 + 0.005 * (k % 60)


def run_lockstep():
    """(overrides the craft took at each tick [(tick, throttle PWM)], pwc/odom [(stamp, x, y)],
    the craft's state at each tick {tick: (x, y)})."""
    port = _free_udp_port()
    bp = {s.name: s.default for s in BRIDGE_PARAMS}
    bp.update(url=f'udpin:127.0.0.1:{port}', rate_hz=50.0, telemetry_rate_hz=50.0, throttle_ramp_rate=100.0,
              read_vehicle_params=False)
    odom = []
    done = threading.Event()
    io = LinkThread(bp, odom.append, lambda fix: None, _Log(), sim_time=True, lockstep=True,
                    on_tick_done=lambda ns: done.set())
    io.ros_clock = io.clock
    vp = {s.name: s.default for s in datum_specs() + PLANT_MODEL_SPECS + SIM_TIME_SPECS + VEHICLE_SPECS}
    vp.update(url=f'udpout:127.0.0.1:{port}', arm_on_start=True)
    cfg, _ = vehicle_setup(vp)
    craft = SimulatedCraft(vp)
    rover = SimulatedRover(craft, vp['datum_lat'], vp['datum_lon'], cfg, start_time=0.0)
    loop = VehicleLoop(craft, rover, SimulatedTime(1.0, 0.0), 0.02, lambda: None, lambda: None, None,
                       lambda: 0, lambda text: None)
    conn = open_connection(vp)
    taken, truth = [], {}
    io.start()
    try:
        for k in range(TICKS):
            ns = k * TICK_NS
            # the clock master: what the bridge sent up to the last tick in, step to this tick, telemetry out
            out = loop.step_to(ns * 1e-9, drain_connection(conn))
            taken += [(ns, th) for _t, kind, _s, th in loop.new_controls() if kind == 'rc_override']
            s = craft.state_enu()
            truth[ns] = (s.x, s.y)
            conn.write(out)
            # the bridge's participant at /clock ns: the commands of the last tick, then the tick
            t = ns * 1e-9
            io.put(('throttle', t, throttle_at(k)))
            io.put(('steer', t, 0.0))
            done.clear()
            io.put(('tick', ns))
            assert done.wait(10.0), f'the bridge did not finish tick {ns}'
            assert io.tick_done(ns)
    finally:
        io.stop()
        conn.close()
    return taken, [(round(st.t * 1e9), st.x, st.y) for st in odom], truth


def test_the_craft_applies_each_ticks_override_at_the_next_tick_and_telemetry_is_the_state_at_the_tick():
    taken, odom, truth = run_lockstep()
    cfg = command_config({s.name: s.default for s in BRIDGE_PARAMS})
    # the bridge drives once the link is up and the craft armed (about 1 s: the vehicle's 1 Hz HEARTBEAT);
    # from then on the craft takes exactly one override per tick, computed from the commands of the tick before
    first = taken[0][0] // TICK_NS
    assert first <= 60, taken[:3]
    ticks = [ns for ns, _ in taken]
    assert ticks == [k * TICK_NS for k in range(first, TICKS)], ticks[:10]
    for ns, pwm in taken[5:]:
        assert pwm == throttle_pwm(throttle_at(ns // TICK_NS - 1), cfg), (ns, pwm)
    # pwc/odom: stamped with a tick and the craft's state there (1e-7 deg); once the bridge has asked
    # for 50 Hz telemetry (at link up, before it drives), one at every tick
    stamps = [ns for ns, _x, _y in odom]
    assert len(set(stamps)) == len(stamps)
    assert set(stamps) >= {k * TICK_NS for k in range(first, TICKS)}
    for ns, x, y in odom:
        assert ns % TICK_NS == 0 and ns in truth
        assert abs(x - truth[ns][0]) < 0.02 and abs(y - truth[ns][1]) < 0.02, (ns, x, y, truth[ns])
    assert truth[(TICKS - 1) * TICK_NS][0] - truth[first * TICK_NS][0] > 0.5     # the override drove it


def test_two_lockstep_runs_over_the_link_are_identical():
    a, b = run_lockstep(), run_lockstep()
    assert a[0] == b[0]
    assert a[1] == b[1]


def test_drain_connection_takes_every_datagram_waiting():
    port = _free_udp_port()
    vp = {s.name: s.default for s in datum_specs() + PLANT_MODEL_SPECS + SIM_TIME_SPECS + VEHICLE_SPECS}
    conn = open_connection(dict(vp, url=f'udpin:127.0.0.1:{port}'))
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for i in range(5):
            tx.sendto(b'datagram %d;' % i, ('127.0.0.1', port))
        assert drain_connection(conn) == b''.join(b'datagram %d;' % i for i in range(5))
        t0 = time.monotonic()
        assert drain_connection(conn) == b''
        assert time.monotonic() - t0 < 0.5          # nothing waiting: returns at once
    finally:
        tx.close()
        conn.close()
