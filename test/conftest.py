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
The suite's set-up: helpers importable, markers, hypothesis profiles.

The tests are in folders by kind: unit/ (the law, the physics, files and
recorder, no ROS), closed_loop/ (simulator and law run together in one
process), ros/ (nodes, wire format, parameters, lockstep over DDS, colcon)
and lint/ (ament linters and the package's layering); support/ holds the
helpers they import (ROS fixtures, the frozen reference law, paths).

Two hypothesis profiles, chosen by the environment variable HYPOTHESIS_PROFILE:

``ci`` (the default, with or without CI set)
    Fixed examples: derandomize=True, no example database (nothing carries
    over from one run to the next), deadline=None, print_blob=True, no
    too_slow health check. ``make test`` passes or fails the same way on
    every run and every machine.
``explore`` (``HYPOTHESIS_PROFILE=explore make test``)
    New random examples on every run, EXPLORE_FACTOR times as many, and the
    default example database (.hypothesis/): a failure found is replayed
    first on the next run until it is fixed. Run it on purpose, to look for
    bugs; turn each one found into an explicit @example or a plain test.

A test's own ``@settings(max_examples=...)`` overrides the profile's, so the
property tests take their counts from ``examples(n)``: n under ci, n times
EXPLORE_FACTOR under explore. Any other profile name is an error. (pytest
--hypothesis-profile=NAME, hypothesis' own option, still overrides this.)
"""

import os
import sys

from hypothesis import HealthCheck
from hypothesis import settings
import pytest

BASE_EXAMPLES = 100                 # max_examples of the ci profile (hypothesis' default)
EXPLORE_FACTOR = 10

settings.register_profile('ci', parent=settings.get_profile('default'),
                          max_examples=BASE_EXAMPLES, derandomize=True, database=None,
                          deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])   # timing, not data
settings.register_profile('explore', parent=settings.get_profile('default'),
                          max_examples=BASE_EXAMPLES * EXPLORE_FACTOR, derandomize=False,
                          deadline=None, print_blob=True)
PROFILES = ('ci', 'explore')
PROFILE = os.environ.get('HYPOTHESIS_PROFILE', 'ci')
if PROFILE not in PROFILES:
    raise pytest.UsageError(f'HYPOTHESIS_PROFILE={PROFILE!r}: no such hypothesis profile '
                            f'(test/conftest.py has {", ".join(PROFILES)})')
settings.load_profile(PROFILE)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), 'support'))


def examples(n):
    """Return the max_examples for a test that runs ``n`` under ci: scaled as the profile."""
    return max(1, n * settings().max_examples // BASE_EXAMPLES)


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
