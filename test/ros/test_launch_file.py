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
launch/mobman.launch.py: its argument checks and what it starts, with and without launch.

``launch`` is not installed here, so the file's logic is run against
stand-ins of the launch classes that record how they were built: which
nodes, which shutdown handler for each, and a refusal naming the bad
argument before any node is made. With ``launch`` importable (a Jazzy
workspace), a launch with a bad argument is also run for real and must fail.
"""

import importlib.util
import os
import sys
import types

import pytest
from repo_paths import ROOT

PATH = os.path.join(ROOT, 'launch', 'mobman.launch.py')


def _load():
    spec = importlib.util.spec_from_file_location('mobman_launch', PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Made:
    """A stand-in launch class: keeps the arguments it was built with."""

    def __init__(self, *args, **kwargs):
        """Keep args and kwargs."""
        self.args, self.kwargs = args, kwargs


@pytest.fixture
def stand_ins(monkeypatch):
    """Put stand-in launch, launch_ros and ament_index_python modules in sys.modules."""
    classes = {
        'launch': ['LaunchDescription'],
        'launch.actions': ['DeclareLaunchArgument', 'OpaqueFunction', 'EmitEvent',
                           'RegisterEventHandler'],
        'launch.event_handlers': ['OnProcessExit'],
        'launch.events': ['Shutdown'],
        'launch_ros': [],
        'launch_ros.actions': ['Node'],
        'ament_index_python': [],
        'ament_index_python.packages': [],
    }
    for name, names in classes.items():
        module = types.ModuleType(name)
        for cls in names:
            setattr(module, cls, type(cls, (Made,), {}))
        monkeypatch.setitem(sys.modules, name, module)
    sys.modules['ament_index_python.packages'].get_package_share_directory = lambda _: ROOT
    return _load()


def _values(module, **changes):
    values = {name: module.default_value(name, ROOT) for name in module.ARGUMENTS}
    values.update(changes)
    return values


def _context(values):
    return types.SimpleNamespace(launch_configurations=values)


def test_the_defaults_are_valid_and_each_bad_argument_is_named(tmp_path):
    """A mode outside lockstep/realtime, a missing file, a bag folder that exists: named."""
    module = _load()
    assert module.argument_errors(_values(module)) == []
    assert module.argument_errors(_values(module, mode='realtime', bag=str(tmp_path / 'b'))) == []
    (error,) = module.argument_errors(_values(module, mode='fast'))
    assert error.startswith("mode: 'fast'") and 'lockstep' in error
    for name in module.FILES:
        (error,) = module.argument_errors(_values(module, **{name: str(tmp_path / 'none')}))
        assert error.startswith(f'{name}: no such file')
    (error,) = module.argument_errors(_values(module, bag=str(tmp_path)))
    assert error.startswith('bag:') and 'exists' in error
    assert module.argument_errors(_values(module, bag_reliability='best_effort')) == []
    (error,) = module.argument_errors(_values(module, bag_reliability='lossy'))
    assert error.startswith("bag_reliability: 'lossy'") and 'best_effort' in error


def test_the_description_declares_every_argument_then_checks_them(stand_ins):
    """One DeclareLaunchArgument per argument, defaults in the share folder, then the check."""
    description = stand_ins.generate_launch_description()
    (entities,) = description.args
    declared = {a.args[0]: a.kwargs['default_value'] for a in entities[:-1]}
    assert declared == _values(stand_ins)
    assert entities[-1].kwargs['function'] is stand_ins.launch_setup


@pytest.mark.parametrize('bag', [False, True])
def test_every_node_shuts_the_launch_down_when_it_exits(stand_ins, tmp_path, bag):
    """The sim and the controller: an OnProcessExit -> Shutdown each; bag:=DIR is the sim's."""
    values = _values(stand_ins, bag=str(tmp_path / 'bag') if bag else '')
    entities = stand_ins.launch_setup(_context(values))
    nodes = [e for e in entities if type(e).__name__ == 'Node']
    handlers = [e for e in entities if type(e).__name__ == 'RegisterEventHandler']
    executables = [n.kwargs['executable'] for n in nodes]
    assert executables == ['sim', 'controller']
    assert len(handlers) == len(nodes)
    for node, handler in zip(nodes, handlers):
        (on_exit,) = handler.args
        assert type(on_exit).__name__ == 'OnProcessExit'
        assert on_exit.kwargs['target_action'] is node
        (emit,) = on_exit.kwargs['on_exit']
        assert type(emit.kwargs['event']).__name__ == 'Shutdown'
    sim = nodes[0]
    assert sim.kwargs['parameters'][1] == {'scenario': values['scenario'], 'mode': 'lockstep'}
    recorded = {'bag': str(tmp_path / 'bag'), 'bag_reliability': 'reliable'} if bag else {}
    assert sim.kwargs['parameters'][3] == recorded


def test_a_bad_argument_stops_the_launch_before_any_node(stand_ins, monkeypatch):
    """The refusal names the argument; no Node was built."""
    made = []
    node_class = sys.modules['launch_ros.actions'].Node
    monkeypatch.setattr(node_class, '__init__',
                        lambda self, *a, **k: made.append(k))
    with pytest.raises(RuntimeError, match="mode: 'fast'"):
        stand_ins.launch_setup(_context(_values(stand_ins, mode='fast')))
    assert made == []


def test_with_launch_installed_a_bad_mode_fails_the_launch():
    """A Jazzy workspace: LaunchService runs the file with mode:=fast and returns non-zero."""
    pytest.importorskip('launch')
    pytest.importorskip('launch_ros')
    from launch import LaunchDescription
    from launch import LaunchService
    from launch.actions import IncludeLaunchDescription
    from launch.launch_description_sources import PythonLaunchDescriptionSource
    service = LaunchService()
    service.include_launch_description(LaunchDescription([IncludeLaunchDescription(
        PythonLaunchDescriptionSource(PATH), launch_arguments={'mode': 'fast'}.items())]))
    assert service.run() != 0


@pytest.mark.parametrize('tilt', [False, True])
def test_a_controller_with_force_tilt_starts_the_simulator_with_publish_imu(
        stand_ins, tmp_path, tilt):
    """The controller_params file's force_tilt decides publish_imu; an unreadable file says no."""
    shipped = open(_values(stand_ins)['controller_params']).read()
    path = tmp_path / 'controller.yaml'
    assert shipped.count('force_tilt: true') == 1
    path.write_text(shipped.replace('force_tilt: true', f'force_tilt: {str(tilt).lower()}'))
    assert stand_ins.controller_tilts(str(path)) is tilt
    entities = stand_ins.launch_setup(_context(_values(stand_ins,
                                                       controller_params=str(path))))
    sim = [e for e in entities if type(e).__name__ == 'Node'][0]
    assert sim.kwargs['parameters'][2] == ({'publish_imu': True} if tilt else {})
    (tmp_path / 'broken.yaml').write_text('controller: [')
    assert stand_ins.controller_tilts(str(tmp_path / 'broken.yaml')) is False
    assert stand_ins.controller_tilts(str(tmp_path / 'none.yaml')) is False


def test_a_controller_file_without_force_tilt_gets_the_schemas_default(stand_ins, tmp_path):
    """controller_tilts reads a missing force_tilt as the schema's default (on)."""
    from mobman_control.params import SPECS
    default = SPECS['force_tilt'].default
    shipped = open(_values(stand_ins)['controller_params']).read()
    path = tmp_path / 'controller.yaml'
    kept = [line for line in shipped.splitlines() if 'force_tilt:' not in line]
    path.write_text('\n'.join(kept))
    assert 'force_tilt:' not in path.read_text()
    assert stand_ins.controller_tilts(str(path)) is default is True
