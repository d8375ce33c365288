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
Which controller runs: the adaptive law or a baseline, chosen by the ``law`` parameter.

Three controllers share one interface (constructor ``(config, geometry,
reference, dt)``, ``step(meas)`` -> 5 efforts, ``reset()``, ``set_config``,
``telemetry`` and the state attributes the recorder and the node read):

* the default adaptive law (``law: adaptive``, config/controller.yaml);
* the PD baseline: the same law with its adaptation off, which the schema
  expresses with no new switch (:data:`PD_VALUES`, config/controller_pd.yaml):
  no robust adaptive term (c_hat = 0 and gamma = 0, so it stays 0) and no
  surface estimator (surface_gain = 0, so alpha_hat stays surface_initial);
* the computed-torque baseline (``law: computed_torque``,
  config/controller_computed_torque.yaml): mobman_control.computed_torque.

:func:`make_law` builds the one a Config asks for; docs/baselines.md compares them.
"""

from .law import ForceMotionLaw

#: The PD baseline's values over the default law's (config/controller_pd.yaml).
PD_VALUES = {
    'gamma': (0.0,) * 5,            # c_hat_dot of (43) is -h c_hat: 0 stays 0
    'c_hat_initial': (0.0,) * 5,    # the robust term of (38) is sum c_hat_i (...) = 0
    'c_hat_min': 0.0,               # the projection would lift c_hat to its floor
    'surface_gain': 0.0,            # the surface estimator's rate is 0: W_hat frozen
}

#: The computed-torque baseline's values (config/controller_computed_torque.yaml). Its
#: adaptive entries are those of the PD baseline (it reads none of them); the surface it
#: is given is the paper's true alpha (the experiment harness gives each run's own).
COMPUTED_TORQUE_VALUES = dict(PD_VALUES, law='computed_torque', surface_initial=0.05)


def adaptation_off(config):
    """Return True when the adaptive terms of the law are zero and the surface frozen."""
    return (all(c == 0.0 for c in config.c_hat_initial)
            and all(g == 0.0 for g in config.gamma)
            and config.c_hat_min == 0.0
            and config.surface_from_force and config.surface_gain == 0.0
            and not config.use_tau_h)


def make_law(config, geometry, reference, dt, urdf=None, surface=None):
    """
    Return the controller ``config.law`` names, built for geometry, reference and dt.

    urdf (the robot's URDF as XML text) and surface (the true alpha) are what
    a harness that knows the plant hands the computed-torque law; without
    them it reads the file ``config.model_urdf`` and takes
    ``config.surface_initial``. The adaptive law ignores both.
    """
    if config.law == 'computed_torque':
        from .computed_torque import ComputedTorqueLaw    # Pinocchio only when used
        return ComputedTorqueLaw(config, geometry, reference, dt, urdf=urdf, surface=surface)
    return ForceMotionLaw(config, geometry, reference, dt)
