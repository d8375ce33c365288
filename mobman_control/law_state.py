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
contact, the low-passed force, the wheel-torque factor, the governed
reference clock) and what the law differences against the previous step (its
time stamp, the last row of L, Jcal, q_dot). The law's
reset() is ``LawState.initial(config)``; nothing else holds state.
"""

from dataclasses import dataclass, fields
import struct
from typing import Optional

import numpy as np


# mu (4), vartheta (5), c_hat (5) and W_hat (2) are views of one array of 16
# floats, so that a step reads them with one tolist() and writes them with one
# pack_into (a third of the cost of item assignments).
MU, VARTHETA, C_HAT, W_HAT = slice(0, 4), slice(4, 9), slice(9, 14), slice(14, 16)
_VIEWS = ('mu', 'vartheta', 'c_hat', 'w_hat')
_pack_arrays = struct.Struct('16d').pack_into


@dataclass(eq=False, slots=True)
class LawState:
    """The states of ForceMotionLaw; the arrays are updated in place by ``advance``."""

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
    arrays: np.ndarray                 # (16) mu, vartheta, c_hat, W_hat are views of it
    w_general: Optional[tuple]         # all m entries of W_hat of a polynomial surface, or None
    traction: float = 1.0              # the factor on the wheel torques (traction.py)
    clock: Optional[tuple] = None      # the governed reference clock (t, s, sigma, sigma_dot)
    planned_at: Optional[float] = None  # when the start was last planned (change 25)
    replans: int = 0                   # new starts planned since the first (change 25)

    @property
    def surface_estimate(self):
        """Return every entry of W_hat: w_general for a polynomial surface, else w_hat."""
        return self.w_general if self.w_general is not None else self.w_hat

    @classmethod
    def initial(cls, config, surface=None):
        """
        Return the state before the first step under config (c_hat, W_hat from it).

        With a surface model that is not diagonal (a polynomial), its m
        entries of W_hat start at surface_initial in w_general, and w_hat
        shows the first two.
        """
        arrays = np.zeros(16)
        arrays[C_HAT] = config.c_hat_initial
        arrays[W_HAT] = config.surface_initial
        general = None
        if surface is not None and not surface.diagonal:
            general = (float(config.surface_initial),) * surface.m
        return cls(
            eta=0.0, mu=arrays[MU], vartheta=arrays[VARTHETA], force_integral=0.0,
            out_of_contact=0.0, force_filtered=None, c_hat=arrays[C_HAT],
            w_hat=arrays[W_HAT], omega_hat=0.0, t_prev=None, l_row_prev=None,
            jcal4_prev=None, q_dot_prev=None, arrays=arrays, w_general=general, traction=1.0,
            clock=None, planned_at=None, replans=0)

    def __getstate__(self):
        """Return the fields for copy and pickle; the four views are rebuilt from arrays."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _VIEWS}

    def __setstate__(self, state):
        """Set the fields of a copy; mu, vartheta, c_hat, W_hat become views of its arrays."""
        for name, value in state.items():
            setattr(self, name, value)
        a = self.arrays
        self.mu, self.vartheta, self.c_hat, self.w_hat = a[MU], a[VARTHETA], a[C_HAT], a[W_HAT]

    def advance(self, eta, mu, vartheta, force_integral, c_hat, w1, w2, omega_hat):
        """
        Take the integrated states of one step.

        mu (4), vartheta (5) and c_hat (5) are sequences of floats; they are
        written into the arrays, which keep their identity (callers may hold
        them).
        """
        self.eta = eta
        self.force_integral = force_integral
        self.omega_hat = omega_hat
        _pack_arrays(self.arrays, 0, *mu, *vartheta, *c_hat, w1, w2)
