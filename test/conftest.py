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

"""Make test helpers in this folder importable and register markers."""

import os
import sys

from hypothesis import settings

# CI runs the property tests on a fixed set of examples (a failure there is
# reproducible); elsewhere hypothesis explores new ones on every run.
settings.register_profile('ci', derandomize=True, print_blob=True)
if os.environ.get('CI'):
    settings.load_profile('ci')

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def pytest_configure(config):
    for name in ('linter', 'flake8', 'pep257', 'copyright', 'slow', 'ros'):
        config.addinivalue_line('markers', name + ': ' + name + ' tests')


def pytest_collection_modifyitems(session, config, items):
    """
    Run the linters first, before any test starts ROS or DDS threads.

    flake8 forks worker processes; a fork after rclpy has started its threads
    can hang (seen here when test_flake8 ran after the ROS node tests).
    """
    items.sort(key=lambda item: 0 if item.get_closest_marker('linter') else 1)
