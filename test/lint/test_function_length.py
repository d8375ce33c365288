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

"""The law stays readable: no function of mobman_control is longer than 80 lines."""

import ast
import glob
import os

from repo_paths import ROOT

MAX_LINES = 80


def long_functions(path, limit=MAX_LINES):
    """Return (name, lines) of every function or method in ``path`` longer than ``limit``."""
    with open(path, encoding='utf-8') as f:
        tree = ast.parse(f.read(), path)
    return [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            and n.end_lineno - n.lineno + 1 > limit]


def test_no_function_of_the_law_package_is_over_80_lines():
    """Counted from the def line to the last line, docstring included."""
    paths = sorted(glob.glob(os.path.join(ROOT, 'mobman_control', '*.py')))
    assert paths
    found = {os.path.basename(p): long_functions(p) for p in paths}
    assert not {k: v for k, v in found.items() if v}, found


def test_the_count_sees_a_long_function(tmp_path):
    """A made-up 81-line function is found, an 80-line one is not."""
    body = ''.join(f'    x{i} = {i}\n' for i in range(79))
    (tmp_path / 'a.py').write_text('def f():\n' + body + '    return 0\n')
    (tmp_path / 'b.py').write_text('def g():\n' + body)
    assert long_functions(str(tmp_path / 'a.py')) == [('f', 81)]
    assert long_functions(str(tmp_path / 'b.py')) == []
