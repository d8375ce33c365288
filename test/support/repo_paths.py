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

"""Where the repository is, and the source trees the ament linters check."""

import os

#: The repository's root (this file is test/support/repo_paths.py).
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: The source trees the ament linters check (never .venv, build or install).
LINT_PATHS = [
    os.path.join(ROOT, p)
    for p in ('mobman_control', 'mobman_sim', 'mobman_ros', 'mobman_experiment', 'test',
              'launch', 'setup.py')
    if os.path.exists(os.path.join(ROOT, p))
]
