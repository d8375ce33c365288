# Copyright 2026 mobman maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
colcon build installs what ros2 run and ros2 launch look for.

``ros2 run mobman sim`` finds the package prefix through the ament index
(share/ament_index/resource_index/packages/mobman) and runs
``<prefix>/lib/mobman/sim``. The ros2 CLI and launch are not installable
here, so the same lookup is done with ament_index_python, the installed
executable is started, and the launch file's structure is checked by
parsing it.
"""

import ast
import os
import shutil
import signal
import subprocess
import sys

import pytest
from repo_paths import ROOT
from ros_fixtures import domain_id
from ros_fixtures import ros_env

pytestmark = pytest.mark.ros

COLCON = shutil.which('colcon', path=os.path.dirname(sys.executable)) or shutil.which('colcon')


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """Run colcon build of the repository into a temporary folder; return install/."""
    if COLCON is None:
        pytest.skip('colcon is not installed')
    base = tmp_path_factory.mktemp('colcon')
    cmd = [COLCON, '--log-base', str(base / 'log'), 'build', '--base-paths', ROOT,
           '--build-base', str(base / 'build'), '--install-base', str(base / 'install'),
           '--packages-select', 'mobman']
    proc = subprocess.run(cmd, cwd=str(base), capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return base / 'install'


def test_executables_are_where_ros2_run_looks(install):
    """The ament index resolves the prefix; lib/mobman/{sim,controller} are executable."""
    from ament_index_python.packages import get_package_prefix
    old = os.environ.get('AMENT_PREFIX_PATH')
    os.environ['AMENT_PREFIX_PATH'] = str(install / 'mobman')
    try:
        prefix = get_package_prefix('mobman')
    finally:
        if old is None:
            del os.environ['AMENT_PREFIX_PATH']
        else:
            os.environ['AMENT_PREFIX_PATH'] = old
    assert os.path.samefile(prefix, install / 'mobman')
    assert (install / 'mobman' / 'share' / 'ament_index' / 'resource_index' / 'packages' /
            'mobman').is_file()
    for exe in ('sim', 'controller'):
        path = os.path.join(prefix, 'lib', 'mobman', exe)
        assert os.path.isfile(path) and os.access(path, os.X_OK), path


def test_share_holds_package_xml_config_and_launch(install):
    """package.xml, the parameter files, the paper scenario, the viewer configs, the launch."""
    share = install / 'mobman' / 'share' / 'mobman'
    for rel in ('package.xml', 'config/controller.yaml', 'config/sim.yaml',
                'config/scenarios/paper.yaml', 'config/rviz/mobman.rviz',
                'config/foxglove/mobman.json', 'urdf/mobman.urdf',
                'launch/mobman.launch.py'):
        assert (share / rel).is_file(), rel


def test_installed_sim_starts_and_finds_its_share(install):
    """lib/mobman/sim runs, loads the scenario from the installed share, stops on SIGINT."""
    site = next((install / 'mobman' / 'lib').glob('python3*/site-packages'))
    env = ros_env(domain_id(25))
    env['AMENT_PREFIX_PATH'] = str(install / 'mobman')
    env['PYTHONPATH'] = os.pathsep.join([str(site), env.get('PYTHONPATH', '')])
    proc = subprocess.Popen([str(install / 'mobman' / 'lib' / 'mobman' / 'sim')], env=env,
                            cwd=str(install), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line)
            if 'sim ready' in line:
                break
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    text = ''.join(lines)
    assert 'sim ready: lockstep' in text, text
    assert str(install / 'mobman' / 'share' / 'mobman' / 'config') in text, text


def _launch_nodes(path):
    """Return the keyword arguments of each Node(...) call of a launch file."""
    tree = ast.parse(open(path, encoding='utf-8').read())
    funcs = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in funcs
    nodes = []
    for n in ast.walk(tree):
        if isinstance(n, ast.Call) and getattr(n.func, 'id', None) == 'Node':
            nodes.append({k.arg: k.value for k in n.keywords})
    return nodes


def test_launch_file_starts_both_nodes_wired_together():
    """The launch file: sim and controller of package mobman, sim time, remappings."""
    nodes = _launch_nodes(os.path.join(ROOT, 'launch', 'mobman.launch.py'))
    by_exe = {ast.literal_eval(n['executable']): n for n in nodes}
    assert set(by_exe) == {'sim', 'controller'}
    for n in nodes:
        assert ast.literal_eval(n['package']) == 'mobman'
    ctrl = by_exe['controller']
    assert 'use_sim_time' in ast.unparse(ctrl['parameters'])
    remaps = ast.literal_eval(ctrl['remappings'])
    assert dict(remaps) == {'joint_states': '/sim/joint_states', 'odom': '/sim/odom',
                            'wrench': '/sim/wrench', 'imu': '/sim/imu',
                            '~/effort_commands': '/sim/effort_commands'}
