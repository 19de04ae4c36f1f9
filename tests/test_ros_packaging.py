"""The three packages build with colcon, and every executable of the contract runs
from the install tree: it comes up on the graph, exits 0 on SIGINT, and refuses an
invalid parameter with one line naming it (exit code non-zero, no traceback)."""
import glob
import os
import shutil
import signal
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import pytest

from ros_harness import EXECUTABLES, REPO, RosGraph

pytestmark = pytest.mark.ros

PACKAGES = ('pwc_msgs_py', 'pwc_autopilot_ros', 'pwc_sim_ros')
COLCON = str(Path(sys.executable).with_name('colcon'))

# parameters that keep every socket on loopback while the node starts with its defaults
LOOPBACK = {
    'mavlink_bridge': {'url': 'udpin:127.0.0.1:0'},
    'mavlink_vehicle': {'url': 'udpout:127.0.0.1:9'},
    'lead_wire': {'url': 'udp:127.0.0.1:0'},
}
# a parameter each executable must refuse, and the text its error line must name
BAD_PARAMETER = {
    'lead_ingest': ('lead_timeout', '-1.0'),
    'reference_generator': ('leash_distance', '"thirty"'),
    'surge_controller': ('cmd_timeout', '-5.0'),
    'heading_controller': ('steer_limit_deg', '400.0'),
    'mavlink_bridge': ('command_mode', 'joystick'),
    'plant': ('real_time_factor', '1000.0'),
    'lead_boat': ('path', 'spiral'),
    'mavlink_vehicle': ('signing_key_file', '123'),
    'lead_wire': ('format', 'json'),
    'sea_state_estimator': ('estimator.window', '5.0'),
}


@pytest.fixture(scope='module')
def install_tree(tmp_path_factory):
    base = tmp_path_factory.mktemp('colcon')
    r = subprocess.run([COLCON, '--log-base', str(base / 'log'), 'build', '--base-paths', str(REPO),
                        '--build-base', str(base / 'build'), '--install-base', str(base / 'install')],
                       cwd=str(base), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return base / 'install'


def install_env(install: Path, env: dict) -> dict:
    """What `source install/setup.bash` gives a shell, for these three packages."""
    env = dict(env)
    pyver = f'python{sys.version_info.major}.{sys.version_info.minor}'
    site = [str(install / p / 'lib' / pyver / 'site-packages') for p in PACKAGES]
    env['PYTHONPATH'] = os.pathsep.join(site)  # not the source tree
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(str(install / p) for p in PACKAGES)
    return env


def test_colcon_installs_every_executable_and_the_index(install_tree):
    for pkg in PACKAGES:
        assert (install_tree / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg).exists()
        assert (install_tree / pkg / 'share' / pkg / 'package.xml').exists()
    for pkg, exe in EXECUTABLES:
        path = install_tree / pkg / 'lib' / pkg / exe
        assert path.exists() and os.access(path, os.X_OK), path
    assert glob.glob(str(install_tree / 'pwc_sim_ros' / 'share' / 'pwc_sim_ros' / 'config' / 'plant.yaml'))
    # every config file and scenario where `ros2 pkg prefix --share` finds it, and the launch file
    for pkg in ('pwc_autopilot_ros', 'pwc_sim_ros'):
        share = install_tree / pkg / 'share' / pkg
        assert sorted(p.name for p in (share / 'config').glob('*.yaml')) == \
            sorted(p.name for p in (REPO / 'config').glob('*.yaml'))
        assert (share / 'config' / 'scenarios' / 'convoy.yaml').is_file()
    assert (install_tree / 'pwc_sim_ros' / 'share' / 'pwc_sim_ros' / 'launch' / 'follow_sim.launch.py').is_file()


def test_root_is_not_a_package():
    assert not (REPO / 'setup.py').exists()
    r = subprocess.run([COLCON, 'list', '--names-only', '--base-paths', str(REPO)], capture_output=True,
                       text=True, cwd=str(REPO), timeout=60)
    assert sorted(r.stdout.split()) == sorted(PACKAGES)


@pytest.mark.parametrize('pkg, exe', sorted(EXECUTABLES))
def test_executable_comes_up_and_exits_cleanly(install_tree, pkg, exe):
    with RosGraph() as g:
        env = install_env(install_tree, g.env)
        argv = [str(install_tree / pkg / 'lib' / pkg / exe), '--ros-args']
        for k, v in LOOPBACK.get(exe, {}).items():
            argv += ['-p', f'{k}:={v}']
        proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            # up = on the graph with everything it serves (the bridge's services come from a companion
            # node after the bridge itself is visible): the SIGINT then tests the running node's exit
            services = {'mavlink_bridge': '/mavlink_bridge/arm'}.get(exe)
            up = g.wait_for(lambda: exe in g.node_names() and (
                services is None or services in [n for n, _ in g.node.get_service_names_and_types()]),
                timeout=30.0)
            if not up:
                proc.kill()
                out = proc.communicate(timeout=5)[0].decode(errors='replace')
                pytest.fail(f'{exe} did not appear on the graph: {g.node_names()}\n{out[-2000:]}')
            os.killpg(proc.pid, signal.SIGINT)
            out = proc.communicate(timeout=20)[0].decode(errors='replace')
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(5)
        assert proc.returncode == 0, out[-2000:]
        assert 'Traceback' not in out, out[-2000:]


@pytest.mark.parametrize('pkg, exe', sorted(EXECUTABLES))
def test_invalid_parameter_is_one_clear_line(install_tree, pkg, exe, tmp_path):
    name, value = BAD_PARAMETER[exe]
    env = install_env(install_tree, dict(os.environ, ROS_LOG_DIR=str(tmp_path), ROS_DOMAIN_ID='0',
                                         ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'))
    argv = [str(install_tree / pkg / 'lib' / pkg / exe), '--ros-args', '-p', f'{name}:={value}']
    for k, v in LOOPBACK.get(exe, {}).items():
        argv += ['-p', f'{k}:={v}']
    r = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode != 0
    err = [line for line in r.stderr.splitlines() if line.strip()]
    assert 'Traceback' not in r.stderr
    assert any(f"invalid parameter '{name}'" in line for line in err), r.stderr
    assert len(err) == 1, r.stderr
