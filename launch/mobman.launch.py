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
Start the simulator and the controller of mobman (ROS 2 Jazzy).

ros2 launch mobman mobman.launch.py [mode:=realtime] [scenario:=FILE]
    [controller_params:=FILE] [sim_params:=FILE]

The controller runs on sim time (the simulator publishes /clock) and reads
the simulator's topics through remappings. The scenario builds the
simulated world; the controller knows its robot and task from its own
parameters (robot.*, desired.*, control_period in controller_params), which
must describe the same robot: the shipped files both describe the paper's.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """Return the launch description: arguments, the sim node, the controller node."""
    share = get_package_share_directory('mobman')
    scenario = LaunchConfiguration('scenario')
    mode = LaunchConfiguration('mode')
    controller_params = LaunchConfiguration('controller_params')
    sim_params = LaunchConfiguration('sim_params')
    return LaunchDescription([
        DeclareLaunchArgument(
            'scenario', default_value=os.path.join(share, 'config', 'scenarios', 'paper.yaml'),
            description='scenario YAML of the simulator (robot, surface, initial state, dt)'),
        DeclareLaunchArgument(
            'mode', default_value='lockstep',
            description='lockstep (one step per command) or realtime (wall-clock timer)'),
        DeclareLaunchArgument(
            'controller_params', default_value=os.path.join(share, 'config', 'controller.yaml'),
            description='controller parameters (ros__parameters YAML keyed by controller)'),
        DeclareLaunchArgument(
            'sim_params', default_value=os.path.join(share, 'config', 'sim.yaml'),
            description='simulator parameters (ros__parameters YAML keyed by sim)'),
        Node(
            package='mobman', executable='sim', name='sim', output='screen',
            parameters=[sim_params, {'scenario': scenario, 'mode': mode}]),
        Node(
            package='mobman', executable='controller', name='controller', output='screen',
            parameters=[controller_params, {'use_sim_time': True}],
            remappings=[
                ('joint_states', '/sim/joint_states'),
                ('odom', '/sim/odom'),
                ('wrench', '/sim/wrench'),
                ('~/effort_commands', '/sim/effort_commands'),
            ]),
    ])
