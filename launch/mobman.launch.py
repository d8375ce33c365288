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
Start the simulator and the controller of mobman (ROS 2 Jazzy), recording on request.

ros2 launch mobman mobman.launch.py [mode:=realtime] [scenario:=FILE]
    [controller_params:=FILE] [sim_params:=FILE] [bag:=DIR]
    [bag_reliability:=best_effort]

The controller runs on sim time (the simulator publishes /clock) and reads
the simulator's topics through remappings. The scenario builds the
simulated world; the controller knows its robot and task from its own
parameters (robot.*, desired.*, control_period in controller_params), which
must describe the same robot: the shipped files both describe the paper's.

The arguments are checked before anything starts: mode is lockstep or
realtime, the three files exist, bag (when given) is a folder that does not
exist yet; a bad one stops the launch with a message naming it. bag:=DIR
makes the simulator record every topic of the graph into a rosbag2 MCAP
bag in DIR from its own process (its bag parameter, as mobman-demo --bag
does; ros2 run mobman recorder records a graph from a process apart);
bag_reliability is its bag_reliability. A
controller_params file that turns force_tilt on starts the simulator with
publish_imu. When any of the nodes exits, the whole launch shuts down.
"""

import os

#: The launch arguments: name -> (default (None: in the share folder), description).
ARGUMENTS = {
    'scenario': (('config', 'scenarios', 'paper.yaml'),
                 'scenario YAML of the simulator (robot, surface, initial state, dt)'),
    'mode': ('lockstep', 'lockstep (one step per command) or realtime (wall-clock timer)'),
    'controller_params': (('config', 'controller.yaml'),
                          'controller parameters (ros__parameters YAML keyed by controller)'),
    'sim_params': (('config', 'sim.yaml'),
                   'simulator parameters (ros__parameters YAML keyed by sim)'),
    'bag': ('', 'record every topic into this new folder (a rosbag2 MCAP bag); empty: off'),
    'bag_reliability': ('reliable', "how the bag takes the loop's topics: reliable "
                        '(nothing lost) or best_effort (losses counted)'),
}
MODES = ('lockstep', 'realtime')
RELIABILITIES = ('reliable', 'best_effort')
FILES = ('scenario', 'controller_params', 'sim_params')


def argument_errors(values):
    """Return what is wrong with the launch arguments (a dict name -> value), one line each."""
    errors = []
    mode = values.get('mode', '')
    if mode not in MODES:
        errors.append(f"mode: '{mode}' is not one of {', '.join(MODES)}")
    for name in FILES:
        path = values.get(name, '')
        if not os.path.isfile(path):
            errors.append(f"{name}: no such file '{path}'")
    bag = values.get('bag', '')
    if bag and os.path.exists(bag):
        errors.append(f"bag: '{bag}' exists already (a bag is written to a new folder)")
    reliability = values.get('bag_reliability', RELIABILITIES[0])
    if reliability not in RELIABILITIES:
        errors.append(f"bag_reliability: '{reliability}' is not one of {', '.join(RELIABILITIES)}")
    return errors


def controller_tilts(path):
    """
    Return True when the controller parameter file turns force_tilt on (its default).

    Such a controller pairs the simulator's ~/imu with each state, so the
    simulator is started with publish_imu; a file that cannot be read says
    nothing here (the controller refuses it with its own message).
    """
    import yaml
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
        # A file that leaves force_tilt out gets the schema's default, on.
        return doc['controller']['ros__parameters'].get('force_tilt', True) is True
    except (OSError, yaml.YAMLError, KeyError, TypeError, AttributeError):
        return False


def default_value(name, share):
    """Return the default of argument name, with share the package's share folder."""
    default = ARGUMENTS[name][0]
    return os.path.join(share, *default) if isinstance(default, tuple) else default


def launch_setup(context, *args, **kwargs):
    """Check the arguments, then return the nodes and the shutdown-on-exit handlers."""
    from launch.actions import EmitEvent
    from launch.actions import RegisterEventHandler
    from launch.event_handlers import OnProcessExit
    from launch.events import Shutdown
    from launch_ros.actions import Node
    values = {name: context.launch_configurations.get(name, '') for name in ARGUMENTS}
    errors = argument_errors(values)
    if errors:
        raise RuntimeError('mobman.launch.py: ' + '; '.join(errors))
    nodes = [
        Node(
            package='mobman', executable='sim', name='sim', output='screen',
            parameters=[values['sim_params'],
                        {'scenario': values['scenario'], 'mode': values['mode']},
                        {'publish_imu': True} if controller_tilts(values['controller_params'])
                        else {},
                        {'bag': os.path.abspath(values['bag']),
                         'bag_reliability': values['bag_reliability']} if values['bag']
                        else {}]),
        Node(
            package='mobman', executable='controller', name='controller', output='screen',
            parameters=[values['controller_params'], {'use_sim_time': True}],
            remappings=[
                ('joint_states', '/sim/joint_states'),
                ('odom', '/sim/odom'),
                ('wrench', '/sim/wrench'),
                ('imu', '/sim/imu'),
                ('~/effort_commands', '/sim/effort_commands'),
            ]),
    ]
    names = ['sim', 'controller']
    handlers = [
        RegisterEventHandler(OnProcessExit(
            target_action=node,
            on_exit=[EmitEvent(event=Shutdown(reason=f'the {name} node exited'))]))
        for name, node in zip(names, nodes)]
    return nodes + handlers


def generate_launch_description():
    """Return the launch description: the arguments, then launch_setup once they are set."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument
    from launch.actions import OpaqueFunction
    share = get_package_share_directory('mobman')
    declared = [DeclareLaunchArgument(name, default_value=default_value(name, share),
                                      description=ARGUMENTS[name][1])
                for name in ARGUMENTS]
    return LaunchDescription(declared + [OpaqueFunction(function=launch_setup)])
