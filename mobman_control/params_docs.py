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
What the parameter schema generates: the shipped YAML files and the docs tables.

``python -m mobman_control.params_docs [ROOT]`` rewrites
``config/controller.yaml``, ``config/controller_paper.yaml``, the two
baselines' ``config/controller_pd.yaml`` and
``config/controller_computed_torque.yaml``, ``config/sim.yaml`` and the
parameter tables of ``docs/ros.md`` (between
their ``<!-- parameters:NODE -->`` markers) from ``mobman_control.params``;
tests check that the committed files are what it writes.
"""

import math
import os
import re
import sys

from .controllers import COMPUTED_TORQUE_VALUES
from .controllers import PD_VALUES
from .params import LAW_SCHEMA
from .params import node_schema
from .params import paper_values
from .params import to_yaml

_PD_HEADER = """\
# The PD baseline (docs/baselines.md): the default law with its adaptation off
# and nothing else changed: no robust adaptive term (c_hat = 0, gamma = 0) and no
# surface estimator (surface_gain = 0: alpha_hat stays surface_initial).
# Generated from mobman_control/params.py and mobman_control/controllers.py
# (python -m mobman_control.params_docs)."""
_CT_HEADER = """\
# The computed-torque baseline (docs/baselines.md): the default law's kinematic
# and force loops with the inverse dynamics of the robot's URDF (model_urdf) and
# the known surface (surface_initial, the paper's true alpha) in place of the
# adaptive terms. mobman-experiment hands it the URDF and alpha of its scenario;
# the controller node needs model_urdf. Generated from mobman_control/params.py
# and mobman_control/controllers.py (python -m mobman_control.params_docs)."""

_HEADERS = {
    'controller.yaml': '# Gains and options of the default law (every fix on), and the\n'
                       "# controller node's own parameters. Generated from\n"
                       '# mobman_control/params.py (python -m mobman_control.params_docs);\n'
                       '# docs/theory.md gives the reasons.',
    'controller_paper.yaml': '# The law as printed (variant "paper"): every fix off, the paper\'s '
                             'gains.\n# K_u1, the saturation width and the surface scaling are '
                             'not in the paper.\n# Generated from mobman_control/params.py '
                             '(python -m mobman_control.params_docs).',
    'controller_pd.yaml': _PD_HEADER,
    'controller_computed_torque.yaml': _CT_HEADER,
    'sim.yaml': "# The simulator node's parameters, with their defaults. Generated from\n"
                '# mobman_control/params.py (python -m mobman_control.params_docs).',
}


def shipped_files():
    """Return {path under the package root: text} of the generated parameter files."""
    defaults = {s.name: s.default for s in LAW_SCHEMA}
    return {
        os.path.join('config', 'controller.yaml'):
            to_yaml(defaults, header=_HEADERS['controller.yaml']),
        os.path.join('config', 'controller_paper.yaml'):
            to_yaml(paper_values(), header=_HEADERS['controller_paper.yaml'],
                    node_parameters=False),
        os.path.join('config', 'controller_pd.yaml'):
            to_yaml(dict(defaults, **PD_VALUES), header=_HEADERS['controller_pd.yaml'],
                    node_parameters=False),
        os.path.join('config', 'controller_computed_torque.yaml'):
            to_yaml(dict(defaults, **COMPUTED_TORQUE_VALUES),
                    header=_HEADERS['controller_computed_torque.yaml'], node_parameters=False),
        os.path.join('config', 'sim.yaml'): to_yaml({}, 'sim', header=_HEADERS['sim.yaml']),
    }


def range_text(spec):
    """Return the allowed values of a Spec as text, for descriptors and docs."""
    if spec.type == 'bool':
        return 'true or false'
    if spec.element == 'string':
        if spec.size is not None:
            return f'{spec.size} distinct names'
        return 'one of: ' + ', '.join(spec.choices) if spec.choices else 'any string'
    lo = '-inf' if math.isinf(spec.lo) else repr(spec.lo)
    hi = 'inf' if math.isinf(spec.hi) else repr(spec.hi)
    if spec.size is not None:
        return f'{spec.size or "any number of"} values, each in [{lo}, {hi}]'
    return f'[{lo}, {hi}]'


def _default_text(spec):
    d = spec.default
    if isinstance(d, bool):
        return 'true' if d else 'false'
    if isinstance(d, tuple):
        return '[' + ', '.join(repr(float(v)) if spec.element == 'double' else v
                               for v in d) + ']'
    if isinstance(d, str):
        return "''" if d == '' else d
    return repr(float(d)) if spec.type == 'double' else repr(d)


def parameter_table(specs):
    """Return the Markdown table of some parameters (name, type, default, range, live)."""
    lines = ['| name | type | default | range | live | description |',
             '|---|---|---|---|---|---|']
    for spec in specs:
        live = 'yes' if spec.live else 'no (read-only)'
        lines.append(f'| `{spec.name}` | {spec.type} | `{_default_text(spec)}` | '
                     f'{range_text(spec)} | {live} | {spec.description} |')
    return '\n'.join(lines) + '\n'


def docs_tables():
    """Return {marker name: table} of the tables in docs/ros.md."""
    return {
        'controller': parameter_table(s for s in node_schema('controller')
                                      if s.scope == 'controller'),
        'law': parameter_table(LAW_SCHEMA),
        'sim': parameter_table(node_schema('sim')),
    }


def _marked(name):
    return re.compile(rf'(<!-- parameters:{name} -->\n)(.*?)(<!-- end parameters -->)', re.S)


def with_tables(text):
    """Return the docs text with each marked table replaced by the generated one."""
    for name, table in docs_tables().items():
        text, n = _marked(name).subn(lambda m, t=table: m.group(1) + t + m.group(3), text)
        if n != 1:
            raise ValueError(f'docs: the marker <!-- parameters:{name} --> is missing')
    return text


def main(argv=None):
    """Rewrite the generated files under ROOT (default: the source tree)."""
    argv = sys.argv[1:] if argv is None else argv
    root = argv[0] if argv else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for rel, text in shipped_files().items():
        with open(os.path.join(root, rel), 'w', encoding='utf-8') as f:
            f.write(text)
        print(f'wrote {rel}')
    docs = os.path.join(root, 'docs', 'ros.md')
    with open(docs, encoding='utf-8') as f:
        text = f.read()
    with open(docs, 'w', encoding='utf-8') as f:
        f.write(with_tables(text))
    print('wrote the parameter tables of docs/ros.md')
    return 0


if __name__ == '__main__':
    sys.exit(main())
