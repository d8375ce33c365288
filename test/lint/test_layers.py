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
The package's layers, read from the source with the AST (docs/architecture.md).

Every import statement counts, at module level or inside a function:

* ``mobman_control`` (the law) and ``mobman_sim`` (the physics) import
  neither each other, nor ``mobman_ros``, nor ``mobman_experiment``;
* ``mobman_ros`` imports the law and the physics, never ``mobman_experiment``;
* only ``mobman_ros`` imports rclpy or a ROS interface package;
* no import cycle between modules of the package.
"""

import ast
import os

import pytest
from repo_paths import ROOT

PACKAGES = ('mobman_control', 'mobman_sim', 'mobman_ros', 'mobman_experiment')

#: What each package may import of the others.
ALLOWED = {
    'mobman_control': set(),
    'mobman_sim': set(),
    'mobman_ros': {'mobman_control', 'mobman_sim'},
    'mobman_experiment': {'mobman_control', 'mobman_sim', 'mobman_ros'},
}

#: Top-level names that are ROS: rclpy and the interface packages.
ROS_ROOTS = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'rosgraph_msgs', 'launch',
             'launch_ros', 'rosidl_runtime_py', 'message_filters', 'tf2_ros'}


def is_ros(module):
    """Return True for rclpy and the ROS interface packages (*_msgs, *_srvs, ...)."""
    root = module.split('.')[0]
    return root in ROS_ROOTS or root.endswith(('_msgs', '_srvs', '_interfaces'))


def modules():
    """Return {dotted module name: path} of every module of the four packages."""
    out = {}
    for package in PACKAGES:
        for name in sorted(os.listdir(os.path.join(ROOT, package))):
            if name.endswith('.py'):
                stem = name[:-3]
                dotted = package if stem == '__init__' else f'{package}.{stem}'
                out[dotted] = os.path.join(ROOT, package, name)
    return out


def imports_of(dotted, path):
    """Return the absolute names of every module ``path`` imports (relative ones resolved)."""
    with open(path, encoding='utf-8') as f:
        tree = ast.parse(f.read(), path)
    is_package = path.endswith('__init__.py')
    base = dotted.split('.') if is_package else dotted.split('.')[:-1]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parent = base[:len(base) - node.level + 1]
                mod = '.'.join(parent + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
            # 'from pkg import module' imports the module too
            for a in node.names:
                out.add(f'{mod}.{a.name}')
    return out


MODULES = modules()
GRAPH = {m: {i for i in imports_of(m, p) if i in MODULES and i != m}
         for m, p in MODULES.items()}


def test_the_layout_is_found():
    """The walk sees the packages and their modules (a check that can fail)."""
    for package in PACKAGES:
        assert package in MODULES
    assert 'mobman_control.law' in MODULES and 'mobman_ros.controller_node' in MODULES


@pytest.mark.parametrize('module', sorted(MODULES))
def test_imports_run_the_right_way(module):
    """Each package imports only the packages below it."""
    package = module.split('.')[0]
    wrong = sorted(i for i in imports_of(module, MODULES[module])
                   if i.split('.')[0] in PACKAGES and i.split('.')[0] != package
                   and i.split('.')[0] not in ALLOWED[package])
    assert not wrong, f'{module} imports {wrong}'


@pytest.mark.parametrize('module', sorted(MODULES))
def test_only_mobman_ros_imports_ros(module):
    """Only mobman_ros imports rclpy and the ROS interface packages."""
    if module.startswith('mobman_ros'):
        return
    ros = sorted(i for i in imports_of(module, MODULES[module]) if is_ros(i))
    assert not ros, f'{module} imports {ros}'


def find_cycle(graph):
    """Return one import cycle of ``graph`` as a list of modules, or None."""
    state = {}
    stack = []

    def visit(m):
        state[m] = 'open'
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 'open':
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 'done'
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_no_import_cycle():
    """No module reaches itself through the package's imports."""
    cycle = find_cycle(GRAPH)
    assert cycle is None, ' -> '.join(cycle)


def test_the_checks_catch_what_they_look_for():
    """A cycle and a wrong-way import are found in made-up graphs."""
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}}) == ['a', 'b', 'c', 'a']
    assert find_cycle({'a': {'b'}, 'b': set()}) is None
    assert is_ros('std_msgs.msg') and is_ros('rclpy.node') and is_ros('std_srvs.srv')
    assert not is_ros('numpy') and not is_ros('mobman_control.params')
