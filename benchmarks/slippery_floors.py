"""What the four-parameter model cannot hold on ice and sand: effective parameters that depend on the move.

    .venv/bin/python benchmarks/slippery_floors.py [--figure docs/images/effective-params.png]

For each floor (ideal: no irregularities, no sensor noise), the robot drives
a straight leg at 6 rad/s, or turns on the spot at 5.3 rad/s, for a given
duration, from rest to rest, as the navigator does. The effective parameter
of the move is what the thesis's model would need to predict it exactly:
alpha_eff = distance / (r omega T) (both wheels), gamma_eff = angle / (2 r
omega T / b). On a rigid, grippy floor both are flat in the duration; where
the wheels spin at start-up (ice) or slip in proportion to their load
(sand) they are not, and no single (alpha, beta, gamma, psi) fits short and
long moves at once. A second table holds the straight leg (2 s) at wheel
speeds from 2 to 8 rad/s: on sand the bulldozed soil's inertia (eq. T.6)
makes alpha fall with speed, on the rigid floors it does not. Prints both
tables; with --figure, also plots them beside each floor's steady parameters
(`Plant.effective_params`, the truth the estimates are drawn against, at
rest and at each speed).
"""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path

from matplotlib.figure import Figure

from rlsdrive.datatypes import X80PRO, DriveCommand, WheelSpeeds
from rlsdrive.sim.robot import SimulatedRobot

FLOORS = ("cement", "ice", "sand")
DURATIONS = (0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0)
STRAIGHT, TURN = 6.0, 5.3  # rad/s: the thesis path's leg and rotation speeds
SPEEDS = (2.0, 4.0, 6.0, 8.0)  # rad/s: wheel speeds of the speed table
LEG = 2.0  # s: the speed table's straight leg


def straight(floor: str, duration: float, speed: float = STRAIGHT) -> float:
    """alpha_eff of one straight leg of `duration` s at wheel speed `speed` (rad/s) on `floor`."""
    robot = SimulatedRobot(floor, 0, ideal=True)
    robot.drive(DriveCommand(WheelSpeeds(speed, speed), duration))
    pose = robot.true_pose()
    return math.hypot(pose.x, pose.y) / (X80PRO.wheel_radius * speed * duration)


def effective(floor: str, duration: float) -> tuple[float, float]:
    """(alpha_eff, gamma_eff) of one straight leg and one turn of `duration` s on `floor`."""
    r, b = X80PRO.wheel_radius, X80PRO.wheel_separation
    alpha = straight(floor, duration)
    robot = SimulatedRobot(floor, 0, ideal=True)
    robot.drive(DriveCommand(WheelSpeeds(TURN, -TURN), duration))
    thetas = robot.plant.thetas
    turned = sum(math.remainder(b1 - a1, 2.0 * math.pi) for a1, b1 in itertools.pairwise(thetas))
    gamma = turned / (2.0 * r * TURN * duration / b)
    return alpha, gamma


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--figure", type=Path, default=None)
    args = parser.parse_args()
    table = {floor: [effective(floor, t) for t in DURATIONS] for floor in FLOORS}
    steady = {}
    for floor in FLOORS:
        robot = SimulatedRobot(floor, 0, ideal=True)
        steady[floor] = robot.plant.effective_params(robot.plant.surface_at(0.0, 0.0))
    print("effective parameters of one move, from rest to rest (`python benchmarks/slippery_floors.py`)")
    print(f"{'floor':8s} {'':6s} " + " ".join(f"{t:>6.2f}s" for t in DURATIONS) + "   steady")
    for floor in FLOORS:
        p = steady[floor]
        print(
            f"{floor:8s} alpha  "
            + " ".join(f"{a:>7.3f}" for a, _ in table[floor])
            + f"   {(p.alpha + p.beta) / 2:.3f}"
        )
        print(
            f"{'':8s} gamma  "
            + " ".join(f"{g:>7.3f}" for _, g in table[floor])
            + f"   {(p.gamma + p.psi) / 2:.3f}"
        )
    by_speed = {floor: [straight(floor, LEG, w) for w in SPEEDS] for floor in FLOORS}
    steady_at = {}
    for floor in FLOORS:
        robot = SimulatedRobot(floor, 0, ideal=True)
        surface, rim = robot.plant.surface_at(0.0, 0.0), robot.plant.loaded_radii[0]
        steady_at[floor] = [robot.plant.effective_params(surface, rim * w) for w in SPEEDS]
    print(f"\nalpha of a {LEG:g} s straight leg by wheel speed (steady alpha at that speed in brackets)")
    print(f"{'floor':8s} " + " ".join(f"{w:>12.0f}rad/s" for w in SPEEDS))
    for floor in FLOORS:
        cells = (
            f"{a:>7.3f} ({(p.alpha + p.beta) / 2:.3f})"
            for a, p in zip(by_speed[floor], steady_at[floor], strict=True)
        )
        print(f"{floor:8s} " + " ".join(f"{c:>17s}" for c in cells))
    if args.figure:
        figure = Figure(figsize=(13, 3.6))
        speed_axes = figure.add_subplot(1, 3, 3)
        for floor in FLOORS:
            line = speed_axes.plot(SPEEDS, by_speed[floor], "o-", label=floor)[0]
            speed_axes.plot(
                SPEEDS,
                [(p.alpha + p.beta) / 2 for p in steady_at[floor]],
                color=line.get_color(),
                linestyle="--",
                linewidth=0.8,
            )
        speed_axes.set_xlabel("wheel speed [rad/s]")
        speed_axes.set_ylabel("effective alpha")
        speed_axes.set_title(f"alpha of a {LEG:g} s leg by speed")
        speed_axes.grid(True, alpha=0.3)
        for k, (name, index) in enumerate((("alpha (straight legs)", 0), ("gamma (turns on the spot)", 1))):
            axes = figure.add_subplot(1, 3, k + 1)
            for floor in FLOORS:
                p = steady[floor]
                line = axes.plot(DURATIONS, [v[index] for v in table[floor]], "o-", label=floor)[0]
                truth = (p.alpha + p.beta) / 2 if index == 0 else (p.gamma + p.psi) / 2
                axes.axhline(truth, color=line.get_color(), linestyle="--", linewidth=0.8)
            axes.set_xscale("log")
            axes.set_xlabel("move duration [s]")
            axes.set_ylabel(f"effective {name.split()[0]}")
            axes.set_title(name)
            axes.grid(True, alpha=0.3)
        figure.axes[1].legend()
        figure.suptitle("One move from rest to rest; dashed: the steady parameters (the estimates' truth)")
        figure.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        figure.savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
