"""Model-predictive tracking: body velocities optimised over a horizon, driven through the current model.

Every control tick, from the localizer's pose and the path's polyline:

1. Progress: the closest point of the path, searched forward (`PathProgress`,
   as regulated pure pursuit's step 1), at path length s_0.
2. Reference: from s_0, N = `time_steps` points r_k, heading h_k, spaced by
   the reference speed v_ref(s) over `model_dt`. v_ref is `vx_max`, at most
   sqrt(`max_lateral_accel` / |kappa(s)|) on a curve (kappa: the polyline's
   heading interpolated between its pieces' midpoints, differentiated), and
   falls at `profile_accel` to zero at each corner (a vertex turning more than
   `corner_angle`) and at the goal, and rises at the same rate from the
   start and from each corner.
3. Prediction: commands u_j = (V_j, W_j) held over N / B blocks
   (`control_blocks`); the body velocity follows them with the motors'
   first-order lag tau (`motor_time_constant`), and the pose the unicycle::

       v_{k+1} = v_k + (1 - exp(-dt / tau)) (V_j(k) - v_k)              (M.1)
       theta_{k+1} = theta_k + w_{k+1} dt
       x_{k+1} = x_k + v_{k+1} cos(theta_k + w_{k+1} dt / 2) dt         (M.2)

   The wheel speeds that give (V, W) come from the current alpha..psi (the
   run's `wheel_speeds` through the estimate, eq. 2.13 inverted), so this
   prediction *is* the model's: an exact model makes it the robot's motion,
   a wrong one makes the robot drift from it, and the next tick corrects
   what the model got wrong.
4. Cost, over k = 1..N, with d_k = p_k - r_k and the reference's tangent t_k
   and normal n_k::

       J = sum q_ct (n_k . d_k)^2 + q_at (t_k . d_k)^2 + q_h (theta_k - h_k)^2
           + sum_j q_s |u_j - u_{j-1}|^2                                   (M.3)

   (u_{-1}: the last command), within 0 <= V <= `vx_max`, |W| <= `wz_max`,
   and the steps from the last command within `ax_max`, `az_max` times a
   block's duration.
5. Solver: Gauss-Newton on (M.3) — a least-squares problem in the 2B
   commands — the Jacobian by forward differences of the vectorised rollout
   (2B + 1 rollouts at once), each step a bounded linear least squares
   (`scipy.optimize.lsq_linear`, BVLS), `iterations` times from the last
   tick's solution. The first block's command is applied.
6. Corners and the start: when the path's direction at the progress point
   is more than `corner_angle` off the heading, or at a corner come to
   within 1.5 cm (where the reference stops) the next piece's more than
   0.1 rad, the robot turns on the spot towards it until within 0.1 rad,
   at most `wz_max`, accelerating at `az_max`, and slowing to stop on the
   heading: Nav2's rotate-to-heading step (`rlsdrive.control.rotate`,
   (R.1)-(R.2): |w| <= sqrt(2 az_max |dtheta|)).
7. Done when the robot is within `goal_tolerance` of the path's end, the
   progress point on the path's last 0.6 m. A robot that has passed the end
   outside that tolerance (the progress point at the end: a model far off
   can carry it past, and the speed bound 0 <= V keeps it there) turns on the
   spot towards the end and creeps to it at 0.05 m/s (pursuit's
   `min_approach_linear_velocity`), steering by (P.1) of
   `rlsdrive.control.pursuit`.

`rotating` says whether the last command turns on the spot, as pursuit's
does; `lookahead` is always None (the MPC has no carrot).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import lsq_linear

from rlsdrive.angles import wrap_angle
from rlsdrive.control.progress import FollowsPath, PathProgress
from rlsdrive.control.rotate import rotate_rate
from rlsdrive.datatypes import BodyVelocity, Point, Pose, RobotGeometry
from rlsdrive.paths import WaypointPath
from rlsdrive.settings import ExperimentConfig, MpcSettings

__all__ = ["ModelPredictiveTracker"]

_RESOLUTION = 0.01  # m: the reference profile's spacing along the path
_AT_CORNER = 0.015  # m: the robot has come to a corner within this of it, along the path
_ALIGNED = 0.1  # rad: a turn on the spot ends within this of the path's direction
_SEARCH = 1.5  # m: how far ahead the progress point is searched (pursuit's max_robot_pose_search_dist)
_APPROACH = 0.6  # m: the goal counts only once the progress is on the path's last stretch
_STEP = 1e-4  # the forward difference's step, in m/s and rad/s
_DAMPING = 1e-3  # Levenberg-Marquardt damping of a Gauss-Newton step
_CREEP = 0.05  # m/s: the speed back to a goal passed (pursuit's min_approach_linear_velocity)


def _lag_decay(dt: float, tau: float) -> float:
    """Return the share of the way to its command a first-order lag of constant `tau` goes in `dt` (M.1)."""
    return 1.0 - math.exp(-dt / tau) if tau else 1.0


class ModelPredictiveTracker(FollowsPath):
    """Follows a path's polyline by model-predictive control: `command(pose, dt)` each tick.

    Parameters
    ----------
    path : WaypointPath
        The path; its waypoints are the polyline's vertices.
    settings : MpcSettings
        The horizon, bounds, costs and solver.
    """

    lookahead: Point | None = None
    """No carrot: the MPC follows its whole reference."""

    @classmethod
    def from_settings(
        cls, path: WaypointPath, geometry: RobotGeometry, config: ExperimentConfig, replans: bool
    ) -> ModelPredictiveTracker:
        """Make the tracker for `path` with the config's MPC settings (it always re-plans)."""
        return cls(path, config.tracker.mpc)

    def __init__(self, path: WaypointPath, settings: MpcSettings | None = None) -> None:
        self.settings = s = settings or MpcSettings()
        self._path = PathProgress(path)
        self._profile(s)
        self._block = s.time_steps // s.control_blocks
        self._plan = np.zeros((s.control_blocks, 2))
        self._last = BodyVelocity(0.0, 0.0)
        self._velocity = np.zeros(2)  # the body velocity the lag has reached, by (M.1)
        self._decay = _lag_decay(s.model_dt, s.motor_time_constant)
        self._passed = -math.inf  # the last corner turned, as path length
        self.rotating = False
        self.finished = False

    def command(self, pose: Pose, dt: float) -> BodyVelocity | None:
        """Return the body velocity to hold for the next `dt` s; None once the goal is reached."""
        s = self.settings
        if self.finished:
            return None
        path = self._path
        path.advance(pose.point, _SEARCH)
        if path.at_goal(pose.point, _APPROACH, s.goal_tolerance):
            self.finished = True
            self._last = BodyVelocity(0.0, 0.0)
            self._velocity[:] = 0.0
            return None
        if path.remaining <= 0.0:  # past the end, off it: back to it (7)
            return self._hold(self._to_end(pose, dt), dt)
        start = max(path.progress, self._passed + 1e-3)
        corner = self._corner_ahead(start)
        if corner is not None:  # come to a corner: turn on the spot to the next piece (6)
            error = wrap_angle(self._heading(corner + 1e-3) - pose.theta)
            if abs(error) > _ALIGNED:
                self.rotating = True
                return self._hold(BodyVelocity(0.0, self._turn(error, dt)), dt)
            self._passed = corner
            path.progress = start = corner + 1e-3  # the progress point goes on from the next piece
        error = wrap_angle(self._heading(start) - pose.theta)
        if abs(error) > (_ALIGNED if self.rotating else s.corner_angle):
            self.rotating = True
            return self._hold(BodyVelocity(0.0, self._turn(error, dt)), dt)
        self.rotating = False
        self._solve(pose, start)
        linear, angular = self._plan[0]
        return self._hold(BodyVelocity(float(linear), float(angular)), dt)

    # -- the reference ---------------------------------------------------------------------------------

    def _profile(self, s: MpcSettings) -> None:
        """Tabulate the reference along the path: position, heading (unwrapped) and speed."""
        points, along = self._path.points, self._path.along
        headings = [math.atan2(b.y - a.y, b.x - a.x) for a, b in itertools.pairwise(points)]
        turns = [wrap_angle(h1 - h0) for h0, h1 in itertools.pairwise(headings)]
        self._corners = [along[i + 1] for i, t in enumerate(turns) if abs(t) > s.corner_angle]
        # heading knots: each piece's heading at its midpoint, stepping at a corner's vertex
        knots_s, knots_h = [0.0], [headings[0]]
        unwrapped = headings[0]
        for i, turn in enumerate(turns):
            middle = 0.5 * (along[i] + along[i + 1])
            knots_s.append(middle)
            knots_h.append(unwrapped)
            if abs(turn) > s.corner_angle:
                knots_s.append(along[i + 1])
                knots_h.append(unwrapped)
                unwrapped += turn
                knots_s.append(along[i + 1] + 1e-9)
                knots_h.append(unwrapped)
            else:
                unwrapped += turn
        last = len(headings) - 1
        knots_s += [0.5 * (along[last] + along[last + 1]), along[-1]]
        knots_h += [unwrapped, unwrapped]
        n = max(2, math.ceil(along[-1] / _RESOLUTION) + 1)
        self._s = np.linspace(0.0, along[-1], n)
        self._knots = (np.array(knots_s), np.array(knots_h))  # exact at corners: no table's smearing
        self._h = np.interp(self._s, knots_s, knots_h)
        xs, ys = [p.x for p in points], [p.y for p in points]
        self._x = np.interp(self._s, along, xs)
        self._y = np.interp(self._s, along, ys)
        # curvature: each interval between heading knots turns by its share (a corner's step is no curve)
        knot_s, knot_h = self._knots
        widths = np.diff(knot_s)
        bends = np.where(widths > 1e-6, np.abs(np.diff(knot_h)) / np.maximum(widths, 1e-6), 0.0)
        interval = np.clip(np.searchsorted(knot_s, self._s, side="right") - 1, 0, len(bends) - 1)
        curvature = bends[interval]
        speed = np.minimum(s.vx_max, np.sqrt(s.max_lateral_accel / np.maximum(curvature, 1e-9)))
        for c in self._corners:
            speed[np.searchsorted(self._s, c)] = 0.0
        speed[0] = speed[-1] = 0.0
        ds = self._s[1] - self._s[0]
        for i in range(n - 2, -1, -1):  # the deceleration before corners and the goal
            speed[i] = min(speed[i], math.sqrt(speed[i + 1] ** 2 + 2.0 * s.profile_accel * ds))
        for i in range(1, n):  # the acceleration after the start and corners
            speed[i] = min(speed[i], math.sqrt(speed[i - 1] ** 2 + 2.0 * s.profile_accel * ds))
        self._v = speed

    def _corner_ahead(self, s0: float) -> float | None:
        """Return the next corner not yet turned if the robot has come to within `_AT_CORNER` of it."""
        for c in self._corners:
            if c > self._passed and c - s0 <= _AT_CORNER:
                return c
        return None

    def _reference(self, s0: float) -> tuple[NDArray[np.float64], ...]:
        """Return the N reference points from path length s0: x, y, heading."""
        st = self.settings
        along = np.empty(st.time_steps)
        here = s0
        # the reference stops at the next corner (turned on the spot, step 6) and at the goal; it creeps
        # through the profile's zeros just before them, so that it gets there
        cap = next((c for c in self._corners if c > max(s0, self._passed)), float(self._s[-1]))
        floor = 0.02 * st.vx_max
        for k in range(st.time_steps):
            here = min(here + max(float(np.interp(here, self._s, self._v)), floor) * st.model_dt, cap)
            along[k] = here
        return (
            np.interp(along, self._s, self._x),
            np.interp(along, self._s, self._y),
            np.interp(along, *self._knots),
        )

    def _heading(self, s0: float) -> float:
        """Return the path's direction at path length s0 (unwrapped), in rad."""
        return float(np.interp(s0, *self._knots))

    # -- the optimisation ------------------------------------------------------------------------------

    def _rollout(self, pose: Pose, plans: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Predict M plans at once (M x B x 2): the poses x, y, theta after each step (M x N), by (M.1-2)."""
        st = self.settings
        dt, steps = st.model_dt, np.repeat(plans, self._block, axis=1)
        m = plans.shape[0]
        x = np.full(m, pose.x)
        y = np.full(m, pose.y)
        theta = np.full(m, pose.theta)
        v = np.full(m, self._velocity[0])
        w = np.full(m, self._velocity[1])
        xs, ys, ts = (np.empty((m, st.time_steps)) for _ in range(3))
        for k in range(st.time_steps):
            v = v + self._decay * (steps[:, k, 0] - v)
            w = w + self._decay * (steps[:, k, 1] - w)
            middle = theta + 0.5 * w * dt
            x = x + v * np.cos(middle) * dt
            y = y + v * np.sin(middle) * dt
            theta = theta + w * dt
            xs[:, k], ys[:, k], ts[:, k] = x, y, theta
        return xs, ys, ts

    def _residuals(
        self, pose: Pose, plans: NDArray[np.float64], reference: tuple[NDArray[np.float64], ...]
    ) -> NDArray[np.float64]:
        """Return the weighted residuals of (M.3), one row per plan (M x R)."""
        st = self.settings
        rx, ry, rh = reference
        xs, ys, ts = self._rollout(pose, plans)
        dx, dy = xs - rx, ys - ry
        cos_h, sin_h = np.cos(rh), np.sin(rh)
        across = -sin_h * dx + cos_h * dy
        ahead = cos_h * dx + sin_h * dy
        heading = np.angle(np.exp(1j * (ts - rh)))
        last = np.array([self._last.linear, self._last.angular])
        previous = np.concatenate([np.broadcast_to(last, (plans.shape[0], 1, 2)), plans[:, :-1]], axis=1)
        change = (plans - previous).reshape(plans.shape[0], -1)
        return np.concatenate(
            [
                math.sqrt(st.cross_track_weight) * across,
                math.sqrt(st.along_track_weight) * ahead,
                math.sqrt(st.heading_weight) * heading,
                math.sqrt(st.smoothness_weight) * change,
            ],
            axis=1,
        )

    def _bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the commands' bounds (B x 2): the speed limits, the first block's reach from the last."""
        st = self.settings
        blocks = st.control_blocks
        low = np.tile([0.0, -st.wz_max], (blocks, 1))
        high = np.tile([st.vx_max, st.wz_max], (blocks, 1))
        reach = self._block * st.model_dt
        last = np.array([self._last.linear, self._last.angular])
        step = np.array([st.ax_max, st.az_max]) * reach
        low[0] = np.maximum(low[0], last - step)
        high[0] = np.minimum(high[0], last + step)
        return low, high

    def _solve(self, pose: Pose, s0: float) -> None:
        """Re-optimise the plan from the last tick's (5)."""
        reference = self._reference(s0)
        low, high = self._bounds()
        plan = np.clip(self._plan, low, high)
        size = plan.size
        for _ in range(self.settings.iterations):
            probes = np.repeat(plan[None], size + 1, axis=0).reshape(size + 1, size)
            probes[1:] += _STEP * np.eye(size)
            rows = self._residuals(pose, probes.reshape(size + 1, *plan.shape), reference)
            base = rows[0]
            jacobian = (rows[1:] - base).T / _STEP
            damped = np.vstack([jacobian, math.sqrt(_DAMPING) * np.eye(size)])
            target = np.concatenate([-base, np.zeros(size)])
            flat = plan.ravel()
            step = lsq_linear(damped, target, bounds=(low.ravel() - flat, high.ravel() - flat), method="bvls")
            plan = np.clip((flat + step.x).reshape(plan.shape), low, high)
        self._plan = plan

    # -- commands --------------------------------------------------------------------------------------

    def _turn(self, error: float, dt: float) -> float:
        """Return the turn-on-the-spot rate towards `error` by (R.1)-(R.2), with wz_max and az_max."""
        return rotate_rate(self._last.angular, error, self.settings.wz_max, self.settings.az_max, dt)

    def _to_end(self, pose: Pose, dt: float) -> BodyVelocity:
        """Return the command back to a path's end passed: a turn on the spot towards it, then a creep."""
        end = self._path.points[-1]
        error = wrap_angle(pose.point.bearing_to(end) - pose.theta)
        self.rotating = abs(error) > _ALIGNED
        if self.rotating:
            return BodyVelocity(0.0, self._turn(error, dt))
        distance = pose.point.distance_to(end)
        speed = min(_CREEP, distance / dt)
        return BodyVelocity(speed, 2.0 * speed * math.sin(error) / distance)  # (P.1): kappa = 2 y_c / d^2

    def _hold(self, command: BodyVelocity, dt: float) -> BodyVelocity:
        """Apply `command`: remember it and advance the lag's state by (M.1)."""
        self._last = command
        decay = _lag_decay(dt, self.settings.motor_time_constant)
        self._velocity += decay * (np.array([command.linear, command.angular]) - self._velocity)
        if self.rotating:
            self._plan[:] = [0.0, 0.0]
        return command
