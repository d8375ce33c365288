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
A reference that starts at the robot's state and joins the path: the start maneuver.

The paper's law tracks q_d(t) from t = 0 wherever the robot is: a base that
starts off the path's start, turned away from it or moving, sees a step of
error that its loops close with full efforts (docs/theory.md, change 17).
:func:`plan_start` plans instead, from the state the law measures at its
first step, a motion a differential drive can follow exactly (no sideways
motion, v and omega continuous), in at most four pieces:

1. **brake**: v and omega fall from the measured (v0, omega0) to 0 together,
   v = v0 (1 + cos(pi t / T)) / 2 (the same for omega): the base runs along an
   arc of constant curvature omega0 / v0 and stops;
2. **turn** in place towards the path's start (or away from it, to back onto
   it, whichever turns less);
3. **drive** straight onto the path's start;
4. **turn** in place to the path's starting heading;

each rest-to-rest move on the cosine ramps of mobman_control.paths.ramp_profile
within the maneuver's speed and acceleration limits. Then the path itself,
delayed to start when the maneuver ends; a path that does not start at rest
is first entered from rest (paths.RampedIn, over the time :func:`ramp_time`
that keeps its accelerations within the maneuver's). A start
closer than ``NEAR`` to the path's start skips the turn and the drive, and the
last turn moves the position by what is left (at most ``NEAR``). A robot
already on the path's start pose at its start velocity gets no maneuver.

Given a stroke margin (:func:`stroke_margin`, :func:`tolerant_margin`),
:func:`plan_pieces` replaces a plan whose turns would take the stroke past
its ends by the best of eight plans (change 22) or, with ``detour``, of
those and of detours that first turn in place and drive 0.4 m (change 28).
"""

from collections import namedtuple
import itertools
import math

from .feasibility import GRAVITY
from .feasibility import steepest_under
from .kinematics import tip_position
from .kinematics import wrap_angle
from .paths import _check
from .paths import Delayed
from .paths import Path
from .paths import ramp_profile
from .paths import ramp_state
from .paths import RampedIn
from .surface_models import estimated_height

#: Limits of the maneuver: forward speed (m/s), acceleration (m/s^2), yaw rate (rad/s),
#: yaw acceleration (rad/s^2).
StartLimits = namedtuple('StartLimits', 'speed accel yaw_rate yaw_accel')

#: The largest rate of the ramp-in's quintic smoothstep, tau_ddot T (paths.RampedIn).
RAMP_PEAK = 15.0 / 8.0

#: Below this distance (m) from the path's start the maneuver does not drive.
NEAR = 0.01
#: A robot this close to the path's start state needs no maneuver: position (m),
#: heading (rad), forward speed (m/s), yaw rate (rad/s).
ON_PATH = (1e-3, 1e-3, 1e-3, 1e-3)

#: How long (s) a robot at rest within NEAR of the start, heading on, is moved onto it.
HOLD = 1.0

#: The least share of start_accel and start_yaw_accel that the grip leaves a start (change 26).
GRIP_FLOOR = 0.25

#: The detours of change 28: a turn in place by each of these angles (rad; 0: none) and a
#: straight drive by each of these distances (m), before one of the eight plans.
DETOUR_TURNS = tuple(k * math.pi / 3.0 for k in range(-3, 4))
DETOUR_DRIVES = (-0.4, 0.4)
#: A detour may take this much longer (s) than the default plan.
DETOUR_TIME = 4.0
#: Least stroke margins (m) that differ by less than this count as one (change 28).
MARGIN_STEP = 1e-4

#: One piece of the maneuver: it starts at t0 (s) at pose (x, y, theta) and lasts T (s).
_Piece = namedtuple('_Piece', 'kind t0 T x y th a b c')


def _brake(t, p):
    """Return (x, y, th, v, w, v_dot, w_dot) at t on a brake piece (a = v0, b = omega0)."""
    v0, w0, T = p.a, p.b, p.T
    k = math.pi * t / T
    ratio = 0.5 * (1.0 + math.cos(k))
    g = 0.5 * t + T / (2.0 * math.pi) * math.sin(k)       # the integral of ratio
    rate = -0.5 * math.pi / T * math.sin(k)
    half = 0.5 * w0 * g                                   # half the heading change
    sinc = math.sin(half) / half if abs(half) > 1e-9 else 1.0
    mid = p.th + half                                     # a chord along the mid heading
    run = v0 * g * sinc
    return (p.x - run * math.sin(mid), p.y + run * math.cos(mid), p.th + w0 * g,
            v0 * ratio, w0 * ratio, v0 * rate, w0 * rate)


def _move(t, p):
    """Return the state at t on a turn (a = the angle) or a drive (a = the signed distance)."""
    top, ramp, length = p.b, p.c, abs(p.a)
    s, v, acc = ramp_state(t, top, ramp, p.T, length)
    sign = 1.0 if p.a >= 0.0 else -1.0
    s, v, acc = sign * s, sign * v, sign * acc
    if p.kind == 'turn':
        return p.x, p.y, p.th + s, 0.0, v, 0.0, acc
    return p.x - s * math.sin(p.th), p.y + s * math.cos(p.th), p.th, v, 0.0, acc, 0.0


def _moved(kind, start, amount, top, accel):
    """Return the piece of a rest-to-rest turn or drive by amount from start (t0, x, y, th)."""
    t0, x, y, th = start
    peak, ramp, duration = ramp_profile(top, abs(amount), accel)
    return _Piece(kind, t0, duration, x, y, th, amount, peak, ramp)


def _hold(t, p):
    """Return the state on a hold piece: at rest."""
    return p.x, p.y, p.th, 0.0, 0.0, 0.0, 0.0


_STEPS = {'brake': _brake, 'turn': _move, 'drive': _move, 'hold': _hold}


def _fraction(t, p):
    """Return how far (0 to 1) the piece has gone at t: the share of its distance or angle."""
    if p.kind == 'brake':
        return (0.5 * t + p.T / (2.0 * math.pi) * math.sin(math.pi * t / p.T)) / (0.5 * p.T)
    if p.kind == 'hold':
        x = min(max(t / p.T, 0.0), 1.0)
        return x * x * (3.0 - 2.0 * x)
    return ramp_state(t, p.b, p.c, p.T, abs(p.a))[0] / abs(p.a)


def _end(piece):
    """Return (t, x, y, th) at the end of a piece."""
    x, y, th = _STEPS[piece.kind](piece.T, piece)[:3]
    return piece.t0 + piece.T, x, y, th


def starts_at_rest(path):
    """Return True when the path's speed and yaw rate are 0 at its start."""
    v, w = path.velocity(0.0)
    return v == 0.0 and w == 0.0


def ramp_time(path, limits):
    """
    Return the time (s) that enters path from rest within the maneuver's accelerations.

    On paths.RampedIn over T, v = tau_dot v' peaks in acceleration at
    RAMP_PEAK v' / T (and omega likewise): T = RAMP_PEAK max(|v'(0)| / accel,
    |omega'(0)| / yaw_accel), the path's own rates at its start.
    """
    v, w = path.velocity(0.0)
    return RAMP_PEAK * max(abs(v) / limits.accel, abs(w) / limits.yaw_accel)


def on_path(path, t, pose, v0, w0):
    """Return True when (pose, v0, w0) is the path's state at t within ON_PATH."""
    x, y, th = path.pose(t)
    v, w = path.velocity(t)
    tol = ON_PATH
    return (math.hypot(pose[0] - x, pose[1] - y) <= tol[0]
            and abs(wrap_angle(pose[2] - th)) <= tol[1]
            and abs(v0 - v) <= tol[2] and abs(w0 - w) <= tol[3])


def _turns(short):
    """Return the two ways of a turn whose wrapped angle is short: short first."""
    if short == 0.0:
        return (0.0,)
    return short, short - math.copysign(2.0 * math.pi, short)


def _braked(start_pose, v0, w0, t0, limits):
    """Return ([the brake piece] or [], (t, x, y, th) where the robot comes to rest)."""
    x, y, th = start_pose
    if v0 == 0.0 and w0 == 0.0:
        return [], (t0, x, y, th)
    T = max(0.5 * math.pi * abs(v0) / limits.accel,
            0.5 * math.pi * abs(w0) / limits.yaw_accel)
    head = [_Piece('brake', t0, T, x, y, th, v0, w0, 0.0)]
    return head, _end(head[-1])


def _plans(start_pose, v0, w0, t0, target, limits, every):
    """
    Yield the candidate piece lists onto target, the default first (plan_pieces).

    every False: the default only (toward or away from the start, whichever
    turns less; each turn the shorter way). every True: then the other
    facing, and each turn either way.
    """
    x, y, th = start_pose
    head, cursor = _braked(start_pose, v0, w0, t0, limits)
    dx, dy = target[0] - cursor[1], target[1] - cursor[2]
    distance = math.hypot(dx, dy)
    facing = math.atan2(-dx, dy)                  # the heading whose forward axis is (dx, dy)
    toward = wrap_angle(facing - cursor[3])
    sign = -1.0 if abs(toward) > 0.5 * math.pi else 1.0   # back onto it: the smaller turn
    ways = [sign, -sign] if every and distance > NEAR else [sign]
    for sign in ways:
        first = toward if sign > 0.0 else wrap_angle(toward + math.pi)
        for turn in (_turns(first) if every else _turns(first)[:1]):
            if distance <= NEAR and turn != first:
                continue
            pieces, at = list(head), cursor
            if distance > NEAR:
                if turn != 0.0:
                    pieces.append(_moved('turn', at, turn, limits.yaw_rate, limits.yaw_accel))
                    at = _end(pieces[-1])
                pieces.append(_moved('drive', at, sign * distance, limits.speed, limits.accel))
                at = _end(pieces[-1])
            last = wrap_angle(target[2] - at[3])
            for turn2 in (_turns(last) if every else _turns(last)[:1]):
                yield _finish(pieces, at, turn2, target, (t0, x, y, th), limits)


def _finish(pieces, at, turn, target, start, limits):
    """Return pieces with the last turn (or a hold), headings shifted to end on target[2]."""
    pieces = list(pieces)
    if turn != 0.0:
        pieces.append(_moved('turn', at, turn, limits.yaw_rate, limits.yaw_accel))
    elif not pieces:                              # at rest, heading on, position near
        t0, x, y, th = start
        pieces.append(_Piece('hold', t0, HOLD, x, y, th, 0.0, 0.0, 0.0))
    shift = target[2] - _end(pieces[-1])[3]       # a whole number of turns, to float noise
    return [p._replace(th=p.th + shift) for p in pieces]


def _detours(start_pose, v0, w0, t0, target, limits):
    """
    Yield the detours of change 28: the plans that move the base before the eight.

    Each brakes (if it must), turns in place by a DETOUR_TURNS angle, drives
    straight by a DETOUR_DRIVES distance, then follows one of the eight
    plans of _plans from where it stopped: their turns in place happen
    elsewhere, where they may sweep the tip over less of the surface's slope.
    """
    head, cursor = _braked(start_pose, v0, w0, t0, limits)
    for turn in DETOUR_TURNS:
        for drive in DETOUR_DRIVES:
            pieces, at = list(head), cursor
            if turn != 0.0:
                pieces.append(_moved('turn', at, turn, limits.yaw_rate, limits.yaw_accel))
                at = _end(pieces[-1])
            pieces.append(_moved('drive', at, drive, limits.speed, limits.accel))
            at = _end(pieces[-1])
            for rest in _plans(at[1:], 0.0, 0.0, at[0], target, limits, True):
                shift = rest[0].th - at[3]        # whole turns (rest ends on target[2])
                yield [p._replace(th=p.th + shift) for p in pieces] + rest


def _duration(pieces):
    """Return how long (s) the pieces take."""
    return pieces[-1].t0 + pieces[-1].T - pieces[0].t0


def _poses(pieces, samples=16):
    """Yield the (x, y, th) of the pieces at samples + 1 even times of each."""
    for p in pieces:
        for i in range(samples + 1):
            yield _STEPS[p.kind](p.T * i / samples, p)[:3]


def _worst(pieces, margin, samples=16):
    """Return the least margin(x, y, th) over the poses of the pieces, sampled."""
    worst = math.inf
    for x, y, th in _poses(pieces, samples):
        worst = min(worst, margin(x, y, th))
    return worst


def _least_steps(pieces, margin, need, samples=16):
    """
    Return _worst's least margin in whole MARGIN_STEPs, or None once it falls below need.

    The steps only fall as the poses go by, so a plan that cannot reach
    need is given up at the first pose that shows it (the choice is the
    same, made sooner). A margin that is not a number gives the plan up too.
    """
    worst = math.inf
    for pose in _poses(pieces, samples):
        value = margin(*pose)
        if value != value:                              # NaN: no margin to score
            return None
        worst = min(worst, value)
        if round(worst / MARGIN_STEP) < need:
            return None
    return round(worst / MARGIN_STEP)


def stroke_margin(q, g, surface, w_hat, arm, keep):
    """
    Return margin(x, y, theta): the stroke the base at that pose leaves, predicted (m).

    The tip touches the estimated surface (surface_models.estimated_height,
    W_hat = w_hat, through the tip of q, the measured state at the first
    step) with the arm at arm = (theta1_d, theta2_d): the stroke that puts
    the tip there is theta3 = (h_a + 2 l1 - z_hat(chi_x, chi_y)) / sin theta2
    - 2 l2 - l_tip (the tip formula, kinematics.tip_position; chi_x, chi_y
    taken at the measured theta3). The margin is its distance to the nearer
    end of [0, g.stroke], less keep.
    """
    return _least_margin(q, g, surface, (tuple(w_hat),), arm, keep)


def _least_margin(q, g, surface, estimates, arm, keep):
    """Return margin(x, y, theta): stroke_margin's least over the W_hat of estimates."""
    tip0 = tuple(tip_position(q, g))
    heights = [estimated_height(surface, w, tip0) for w in estimates]
    th1, th2 = arm
    s2 = math.sin(th2)
    top = g.arm_base_height + 2.0 * g.l1
    fixed = 2.0 * g.l2 + g.tip_length

    def margin(x, y, th):
        tip = tip_position((x, y, th, th1, th2, q[5]), g)    # one tip for every estimate
        least = math.inf
        for z_hat in heights:
            th3 = (top - z_hat(tip[0], tip[1])) / s2 - fixed
            least = min(least, min(th3, g.stroke - th3) - keep)
        return least
    return margin


def tolerant_margin(q, g, surface, w_hat, arm, keep, tolerance):
    """
    Return margin(x, y, theta): the least stroke_margin over W_hat / k, W_hat and k W_hat.

    k = tolerance >= 1 (change 28): the surface the law starts from may be
    off by that factor either way, so a plan is scored by the stroke it
    keeps on the worst of the three; tolerance 1 is stroke_margin itself.
    """
    if tolerance == 1.0:
        return stroke_margin(q, g, surface, w_hat, arm, keep)
    return _least_margin(q, g, surface, [tuple(w * f for w in w_hat)
                                         for f in (1.0 / tolerance, 1.0, tolerance)],
                         arm, keep)


def tip_push(q, g, surface, w_hat, arm, force, poses):
    """
    Return the largest horizontal push (N) of lambda_d on the tip with the base at poses.

    The surface is the estimated one (surface_models.estimated_height,
    W_hat = w_hat, through the tip of the measured q); the tip is
    frictionless, so it pushes with lambda_d along the normal:
    lambda_d sin(phi) horizontally, phi the normal's angle from the vertical
    (feasibility.steepest_under) where the tip, with the arm at arm = (theta1_d,
    theta2_d) and the measured theta3, lies over the surface.
    """
    z_hat = estimated_height(surface, tuple(w_hat), tuple(tip_position(q, g)))
    return force * steepest_under(poses, g, arm[0], arm[1], q[5], z_hat)


def grip_limits(limits, grip, force, push):
    """
    Return limits with their accelerations within what the wheels' grip leaves (change 26).

    grip = (mass, friction, share) of plant.*: of the share friction
    (m g - lambda_d) of horizontal force the wheels may use (the feasibility
    check's traction), push (N) holds the surface's push on the tip; the rest
    over the mass is the acceleration a start may ask. accel and yaw_accel
    fall by the same factor, to no less than GRIP_FLOOR of their own;
    limits the grip allows are returned as they are.
    """
    mass, friction, share = grip
    room = share * friction * (mass * GRAVITY - force) - push
    k = min(max(room / (mass * limits.accel), GRIP_FLOOR), 1.0)
    if k >= 1.0:
        return limits
    return limits._replace(accel=limits.accel * k, yaw_accel=limits.yaw_accel * k)


def plan_pieces(start_pose, v0, w0, t0, target, limits, margin=None, detour=False):
    """
    Return the pieces from the robot's (pose, v0, w0) at t0 to rest on the target pose.

    The headings are unwrapped so that the last piece ends on target[2]
    exactly: the robot's heading enters as the angle of its class nearest the
    plan (only its sine and cosine matter to the law). margin: None, or a
    function (x, y, theta) -> the predicted stroke margin (m, negative out of
    the stroke) of the base at that pose (start_stroke_margin). When the
    default plan's least margin is negative, the candidate with the largest
    least margin is taken instead (the other facing, a turn the longer way;
    the earlier candidate on a tie). With detour (change 28), the detours
    (_detours) that take at most DETOUR_TIME longer than the default are
    candidates too, and the choice is the largest least margin in steps of
    MARGIN_STEP, then the shortest plan, then the earlier one.
    """
    plans = _plans(start_pose, v0, w0, t0, target, limits, False)
    default = next(plans)
    if margin is None or _worst(default, margin) >= 0.0:
        return default
    eight = list(_plans(start_pose, v0, w0, t0, target, limits, True))
    if not detour:
        scored = [(_worst(p, margin), -k, p) for k, p in enumerate(eight)]
        return max(scored, key=lambda s: s[:2])[2]
    longest = _duration(default) + DETOUR_TIME
    best, best_key = None, None
    for k, p in enumerate(itertools.chain(
            eight, _detours(start_pose, v0, w0, t0, target, limits))):
        took = _duration(p)
        if k >= len(eight) and took > longest:
            continue
        need = -math.inf                                # the least step that would win
        if best_key is not None:
            need = best_key[0] + (0 if -took > best_key[1] else 1)
        steps = _least_steps(p, margin, need)
        if steps is not None:                           # the earlier one on a tie
            best, best_key = p, (steps, -took)
    return default if best is None else best


class StartManeuver(Path):
    """The planned pieces from the robot's first state, then the path (delayed to join)."""

    def __init__(self, path, start_pose, v0, w0, t0, limits, margin=None, detour=False):
        """Plan from the robot's pose (x, y, theta), v0, omega0 at t0 onto path (plan_pieces)."""
        for key, value in zip(StartLimits._fields, limits):
            _check(f'start_{key}', value, positive=True)
        self.task = path
        inner = path if starts_at_rest(path) else RampedIn(path, ramp_time(path, limits))
        start = inner.pose(0.0)
        self.pieces = plan_pieces(start_pose, v0, w0, t0, start, limits, margin, detour)
        self.t_start = float(t0)
        end = _end(self.pieces[-1])
        self.t_join = end[0]
        # What the last piece leaves of the distance to the start (< NEAR, 0 after a
        # drive) is moved during that piece.
        self._gap = (start[0] - end[1], start[1] - end[2])
        self.joined = Delayed(inner, self.t_join)
        ramp = inner.ramp if isinstance(inner, RampedIn) else 0.0
        self.t_settled = self.t_join + ramp         # at the path's own pace from here on
        self.origin = path.origin
        self.duration = self.joined.duration
        self.key = ('start', tuple(float(v) for v in start_pose), float(v0), float(w0),
                    self.t_start, tuple(limits), type(path).__name__, path.key)

    def poses(self, samples=16):
        """Return the (x, y, theta) of the pieces at samples + 1 even times of each."""
        return list(_poses(self.pieces, samples))

    def span(self):
        """Return the maneuver and one span of the path."""
        return self.t_join + self.joined.span()

    def sample_times(self, samples):
        """Return samples over the maneuver, then the joined path's."""
        first = max(samples // 4, 2)
        own = [self.t_start + (self.t_join - self.t_start) * i / (first - 1)
               for i in range(first)]
        return own + self.joined.sample_times(samples - first)

    def _state(self, t):
        """Return (x, y, th, v, w, v_dot, w_dot) at t, or None on the joined path."""
        if t >= self.t_join:
            return None
        for p in self.pieces:
            if t < p.t0 + p.T:
                break
        local = max(t - p.t0, 0.0)             # before t0: at the start, as at t0
        out = _STEPS[p.kind](local, p)
        if p is self.pieces[-1] and self._gap != (0.0, 0.0):
            s = _fraction(local, p)
            out = (out[0] + s * self._gap[0], out[1] + s * self._gap[1]) + out[2:]
        return out

    def pose(self, t):
        """Return the maneuver's pose, then the joined path's."""
        s = self._state(t)
        return self.joined.pose(t) if s is None else s[:3]

    def velocity(self, t):
        """Return (v_d, omega_d) of the maneuver, then of the joined path."""
        s = self._state(t)
        return self.joined.velocity(t) if s is None else s[3:5]

    def acceleration(self, t):
        """Return (v_d_dot, omega_d_dot) of the maneuver, then of the joined path."""
        s = self._state(t)
        return self.joined.acceleration(t) if s is None else s[5:7]


def plan_start(path, pose, v0, w0, t0, limits, margin=None, detour=False):
    """
    Return the path the law tracks from a robot at pose, moving at (v0, w0), at t0.

    path itself when the robot is on the path's state at t0 (within ON_PATH);
    else a StartManeuver onto the path's start (margin, detour: see plan_pieces).
    """
    if on_path(path, t0, pose, v0, w0):
        return path
    return StartManeuver(path, pose, v0, w0, t0, limits, margin, detour)
