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
Everything the force/motion law carries from one control period to the next.

The integrators and estimates of Section 3 (eta, mu, vartheta, c_hat, W_hat,
omega_hat), the added integrators (the force integral, the time out of
contact, the low-passed force) and what the law differences against the
previous step (its time stamp, the last row of L, Jcal, q_dot). The law's
reset() is ``LawState.initial(config)``; nothing else holds state.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(eq=False, slots=True)
class LawState:
    """The states of ForceMotionLaw; arrays are updated in place by ``advance``."""

    eta: float                         # (28)
    mu: np.ndarray                     # (4) mu_dot = u~, (30)
    vartheta: np.ndarray               # (5) the filter (29); base entries stay 0
    force_integral: float              # integral of e_lambda (N s)
    out_of_contact: float              # time below contact_threshold (s)
    force_filtered: Optional[tuple]    # low-passed contact force (3), if filtering
    c_hat: np.ndarray                  # (5) (43)
    w_hat: np.ndarray                  # (2) W_hat of (41), or of the force-direction estimator
    omega_hat: float                   # (42)
    t_prev: Optional[float]            # time stamp of the previous step
    l_row_prev: Optional[tuple]        # last row of the previous L of (16) (4)
    jcal4_prev: Optional[float]        # the one nonzero entry of the previous Jcal (19)
    q_dot_prev: Optional[list]         # previous q_dot (6), for the paper variant's q_ddot

    @classmethod
    def initial(cls, config):
        """Return the state before the first step under config (c_hat, W_hat from it)."""
        return cls(
            eta=0.0, mu=np.zeros(4), vartheta=np.zeros(5), force_integral=0.0,
            out_of_contact=0.0, force_filtered=None,
            c_hat=np.array(config.c_hat_initial, dtype=float),
            w_hat=np.full(2, config.surface_initial), omega_hat=0.0,
            t_prev=None, l_row_prev=None, jcal4_prev=None, q_dot_prev=None)

    def advance(self, eta, mu, vartheta, force_integral, c_hat, w1, w2, omega_hat):
        """
        Take the integrated states of one step.

        mu (4), vartheta (its three arm entries) and c_hat (5) are sequences
        of floats; the arrays keep their identity (callers may hold them).
        """
        self.eta = eta
        m = self.mu
        m[0], m[1], m[2], m[3] = mu
        v = self.vartheta
        v[2], v[3], v[4] = vartheta
        self.force_integral = force_integral
        ch = self.c_hat
        ch[0], ch[1], ch[2], ch[3], ch[4] = c_hat
        wh = self.w_hat
        wh[0], wh[1] = w1, w2
        self.omega_hat = omega_hat
