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
Where the package's files are (config, urdf, launch, docs), without ROS.

Run from the source tree (a checkout, an editable install) the files are
those beside the code; installed by colcon they are in the package's share
directory, found through the ament index (``ament_index_python``, plain
Python), or under the interpreter's prefix when the index is not set up.
Every part of the package that needs a shipped file asks here.
"""

import os
import sys

PACKAGE = 'mobman'
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _source_tree():
    """Return the source tree this module is in, or None when it runs installed."""
    if os.path.exists(os.path.join(_ROOT, 'package.xml')) and \
            os.path.isdir(os.path.join(_ROOT, 'config')):
        return _ROOT
    return None


def share_directory():
    """Return the directory that holds the package's config/, urdf/ and launch/."""
    root = _source_tree()
    if root is not None:
        return root
    try:
        from ament_index_python.packages import get_package_share_directory
        return get_package_share_directory(PACKAGE)
    except (ImportError, LookupError, OSError, ValueError):
        return os.path.join(sys.prefix, 'share', PACKAGE)


def package_file(*parts):
    """Return the path of one of the package's files (``parts`` under the share directory)."""
    return os.path.join(share_directory(), *parts)
