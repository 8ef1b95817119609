"""Turn-and-go runs: plan a segment, drive it, measure it, update the estimator, record it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.control.heading_hold import HeadingHold
from rlsdrive.datatypes import DriveCommand, KinematicParams, MotionSample, Pose, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.measurement import measure_velocity
from rlsdrive.paths import SegmentKind
from rlsdrive.ports import (
    NO_UPDATE,
    Clock,
    Controller,
    DriveBase,
    Estimator,
    Localizer,
    OutcomeKind,
    PlannedSegment,
    SteeredDrive,
    TruthSource,
    UpdateOutcome,
)
from rlsdrive.run.methods import Method
from rlsdrive.run.progress import CurrentParams, Recorder
from rlsdrive.run.record import RunRecord, SegmentRecord, WaypointRecord, ending
from rlsdrive.run.sensing import SensorJumpError, as_pose
from rlsdrive.settings import ExperimentConfig

__all__ = ["JUMP_MARGIN", "LegLoop", "SegmentTooLongError"]

JUMP_MARGIN = 0.5
"""m: a segment's measured displacement may exceed twice the top speed times its duration by this much
(sensor error, settling) before the reading counts as a sensor fault."""


class SegmentTooLongError(RuntimeError):
    """A planned segment is longer than the configured limit (the estimates diverged)."""


@dataclass(frozen=True, slots=True)
class LegLoop:
    """What one turn-and-go run is driven with: the method, the settings, the robot and its estimator."""

    method: Method
    config: ExperimentConfig
    geometry: RobotGeometry
    drive: DriveBase
    steer: SteeredDrive | None
    localizer: Localizer
    truth: TruthSource | None
    clock: Clock
    estimator: Estimator | None
    current: CurrentParams

    def run(self, controller: Controller, recorder: Recorder) -> RunRecord:
        """Read the pose, plan, drive, read, update, record; until the controller is done.

        A waypoint is recorded when the controller leaves it: after its
        translation, or after the last corrective move towards it.
        """
        with ending(recorder.close, self.drive.stop) as closed:
            pose, true_pose = self._observe()
            recorder.waypoint(WaypointRecord(0, self.clock.now(), pose, true_pose))
            arrived: WaypointRecord | None = None
            while True:
                current = self.current.estimate()
                planned = controller.next_segment(pose, current)
                self.current.planned = planned.params if planned is not None else None
                if arrived is not None and (planned is None or not planned.corrective):
                    recorder.waypoint(arrived)
                    arrived = None
                if planned is None:
                    break
                if planned.command is not None:
                    segment = self._drive(len(recorder.segments), planned, current, pose, true_pose)
                    recorder.segment(segment)
                    pose, true_pose = segment.after, segment.true_after
                if planned.arrives or planned.corrective:
                    arrived = WaypointRecord(planned.target, self.clock.now(), pose, true_pose)
        return closed[0]

    def _observe(self) -> tuple[Pose, Pose | None]:
        measured = self.localizer.locate()
        return measured, (as_pose(self.truth.true_pose()) if self.truth else None)

    def _drive(
        self,
        index: int,
        planned: PlannedSegment,
        current: KinematicParams,
        pose: Pose,
        true_pose: Pose | None,
    ) -> SegmentRecord:
        """Drive one planned segment, measure it, update the estimator; the segment's record."""
        command = planned.command
        assert command is not None
        if command.duration > self.config.navigator.max_segment_duration:
            raise SegmentTooLongError(
                f"refusing to drive a {command.duration:.1f} s {planned.kind} "
                f"(limit {self.config.navigator.max_segment_duration} s) towards waypoint {planned.target}: "
                f"with (alpha, beta, gamma, psi) = {tuple(round(v, 3) for v in current.as_tuple())} "
                "the inverse kinematics asks for wheel speeds far beyond the limit"
            )
        t_start = self.clock.now()
        driven = self._play(planned, command, current)
        after, true_after = self._observe()
        # No robot covers more than its top speed allows: a longer move is the sensor's fault.
        reach = 2.0 * self.geometry.max_linear_speed * command.duration + JUMP_MARGIN
        moved = pose.distance_to(after)
        if moved > reach:
            raise SensorJumpError(
                f"the measured pose moved {moved:.2f} m during a {command.duration:.2f} s {planned.kind} "
                f"(at most {reach:.2f} m at {self.geometry.max_linear_speed:g} m/s): a pose sensor fault"
            )
        velocity = measure_velocity(pose, after, driven.duration, self.config.estimator.speed_measure)
        update, estimate = NO_UPDATE, None
        if self.estimator is not None:
            shortest = self.config.estimator.min_update_duration
            if planned.corrective:
                update = UpdateOutcome(OutcomeKind.SKIPPED, "corrective move")
            elif self.method.gated and driven.duration < shortest:
                update = UpdateOutcome(OutcomeKind.SKIPPED, f"shorter than {shortest} s")
            else:
                estimate = self.estimator.update(
                    MotionSample(driven.wheels, driven.duration, velocity, pose, after)
                )
                update = self.estimator.last_outcome
        return SegmentRecord(
            index=index,
            kind=planned.kind,
            target=planned.target,
            wanted=planned.wanted.velocity,
            wanted_duration=planned.wanted.duration,
            command=driven,
            t_start=t_start,
            t_end=self.clock.now(),
            before=pose,
            after=after,
            true_before=true_pose,
            true_after=true_after,
            measured_velocity=velocity,
            update=update,
            estimate=estimate,
            fallback=planned.fallback,
            true_params=self.truth.true_params() if self.truth else None,
        )

    def _play(self, planned: PlannedSegment, command: DriveCommand, current: KinematicParams) -> DriveCommand:
        """Drive `command`: whole, or in slices when the leg is steered or a filter follows it.

        Returns what was driven: the slices' mean wheel speeds (the estimator's
        sample) and the total duration.
        """
        held = (
            planned.heading
            if self.config.navigator.heading_hold and planned.kind is SegmentKind.TRANSLATION
            else None
        )
        if self.steer is None or not (held is not None or self.localizer.follows_motion):
            self.drive.drive(command)
            return command
        slices = max(math.ceil(command.duration / self.config.navigator.track_period - 1e-9), 1)
        dt = command.duration / slices
        hold = (
            None
            if held is None
            else HeadingHold(
                command.wheels,
                held,
                planned.params or current,
                self.geometry,
                self.config.navigator.heading_gain,
            )
        )
        right = left = 0.0
        for _ in range(slices):
            estimate = self.localizer.track()
            wheels = command.wheels if hold is None else hold.steer(estimate, dt)
            self.steer.hold(DriveCommand(wheels, dt))
            right, left = right + wheels.right, left + wheels.left
        self.steer.come_to_rest()
        return DriveCommand(WheelSpeeds(right / slices, left / slices), command.duration)
