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
What a bag recording can be asked, without rclpy (mobman-demo checks its flags with it).

``reliable``: the recorder takes every topic as its publishers offer it and
is sent again what it missed while their history holds it;
``best_effort``: the volatile topics are taken best effort, so the loop's
publishers keep no account of the recorder and re-send it nothing, and what
it misses is counted (mobman_ros.bag_recorder; docs/outputs.md says what
each costs).
"""

from mobman_control.params import BAG_RELIABILITIES

#: How the recorder may subscribe: the first is the default (the simulator's
#: bag parameter takes the same, from its schema).
RELIABILITIES = BAG_RELIABILITIES

#: Where mobman-demo records its bag: in the simulator's process (the first,
#: the default: its ``bag`` parameter) or in mobman-demo's own observer process.
BAG_PLACES = ('simulator', 'observer')
