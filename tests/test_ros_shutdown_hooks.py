"""run_node stops a node's threads before rclpy shuts down, also when the signal lands inside
the node's __init__ (the bridge's abort at SIGINT, exit -6: node_support docstring)."""
import os
import subprocess
import sys
import textwrap

import pytest

from ros_harness import REPO, _free_domain, ros_env

pytestmark = pytest.mark.ros

SCRIPT = textwrap.dedent('''
    import sys, threading
    import rclpy
    from pwc_msgs_py.node_support import add_shutdown_hook, run_node

    class Interrupted:
        """Starts a thread, registers its stop, then is interrupted before __init__ returns."""
        def __init__(self):
            self.halt = threading.Event()
            self.thread = threading.Thread(target=self.halt.wait, daemon=True)
            add_shutdown_hook(self.stop_first)
            add_shutdown_hook(self.stop)
            self.thread.start()
            raise KeyboardInterrupt   # what a SIGINT landing here raises

        def stop(self):
            self.halt.set()
            self.thread.join(5.0)
            print('stopped', 'alive' if self.thread.is_alive() else 'joined',
                  'rclpy ok' if rclpy.ok() else 'rclpy down', flush=True)

        def stop_first(self):
            print('then the earlier hook', flush=True)

    run_node(Interrupted)
''')


def test_a_stop_registered_in_an_interrupted_init_runs_before_rclpy_shuts_down(tmp_path):
    env = ros_env(_free_domain(), str(tmp_path / 'log'))
    r = subprocess.run([sys.executable, '-c', SCRIPT], env=env, capture_output=True, text=True,
                       timeout=60, cwd=str(REPO))
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.splitlines() == ['stopped joined rclpy ok', 'then the earlier hook'], r.stdout + r.stderr
    assert 'Traceback' not in r.stderr
