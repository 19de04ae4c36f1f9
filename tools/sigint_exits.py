"""Count how mavlink_bridge exits on SIGINT once its services are up (exit code -> runs).

    PYTHONPATH=pwc_msgs_py:pwc_autopilot_ros:pwc_sim_ros python tools/sigint_exits.py [RUNS]

Each run starts the bridge from the source tree on a private ROS graph (own ROS_DOMAIN_ID,
localhost discovery, MAVLink on udpin:127.0.0.1:0), waits until /mavlink_bridge/arm is on the
graph, sends SIGINT to its process group (as the packaging test does) and records the exit code;
the output of a run that did not exit 0 is printed. Exit -6 is the abort of a thread left inside
rclpy at interpreter exit (pwc_msgs_py/node_support.py docstring). Run it next to a
`nice python3 -c 'while True: pass'` for a loaded machine.
"""
import collections
import os
import signal
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tests'))
from ros_harness import RosGraph  # noqa: E402

SERVICE = '/mavlink_bridge/arm'
UP_TIMEOUT = 30.0      # s, as tests/test_ros_packaging.py
EXIT_TIMEOUT = 30.0    # s
GONE_TIMEOUT = 40.0    # s: an aborted participant stays on the graph until its DDS lease (20 s) ends


def main(runs: int) -> dict:
    codes = collections.Counter()
    with RosGraph() as g:
        def on_graph():
            return SERVICE in [n for n, _ in g.node.get_service_names_and_types()]
        for i in range(runs):
            proc = subprocess.Popen([sys.executable, '-m', 'pwc_autopilot_ros.nodes.mavlink_bridge',
                                     '--ros-args', '-p', 'url:=udpin:127.0.0.1:0'], env=g.env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
            if not g.wait_for(on_graph, timeout=UP_TIMEOUT):
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                codes['not up'] += 1
                continue
            os.killpg(proc.pid, signal.SIGINT)
            try:
                out = proc.communicate(timeout=EXIT_TIMEOUT)[0].decode(errors='replace')
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                out = proc.communicate()[0].decode(errors='replace')
            codes[proc.returncode] += 1
            print(f'run {i}: exit {proc.returncode}', flush=True)
            if proc.returncode != 0:
                print(out[-1500:], flush=True)
            g.wait_for(lambda: not on_graph(), timeout=GONE_TIMEOUT)
    return dict(codes)


if __name__ == '__main__':
    print(main(int(sys.argv[1]) if len(sys.argv) > 1 else 30))
