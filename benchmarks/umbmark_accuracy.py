"""UMBmark's accuracy where the truth is known: no slip, no irregularities, no sensor noise.

    PYTHONPATH=src .venv/bin/python benchmarks/umbmark_accuracy.py

For each lab floor, `simulate_umbmark` on `SimulatedRobot(ideal=True,
slip=False)` (seed 0), exact and first-order: how far E_d and E_b land from
the plant's own, as a share of their deviation from 1 (E_d = rho_R / rho_L
from the loaded radii; E_b = (b_e / b) / (rho_mean / r), the turn scaling
with the mean radius over the wheel separation), and the legs' scale
against rho_mean / r. docs/calibration.md, "Accuracy".
"""

from __future__ import annotations

from rlsdrive.run.simulate import RobotOptions
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.studies.umbmark import UmbmarkSettings, simulate_umbmark

FLOORS = ("carpet", "cement", "plywood")


def main() -> None:
    print("| floor | correction | E_d off [% of E_d - 1] | E_b off [% of E_b - 1] | legs' scale off |")
    print("|---|---|---|---|---|")
    for surface in FLOORS:
        plant = SimulatedRobot(surface, 0).plant
        right, left = plant.loaded_radii
        nominal = plant.physics.geometry
        e_d = right / left
        scale = (right + left) / 2 / nominal.wheel_radius
        e_b = (plant.effective_wheel_separation / nominal.wheel_separation) / scale
        for correction in ("exact", "first-order"):
            record = simulate_umbmark(
                surface,
                0,
                settings=UmbmarkSettings(correction=correction),
                robot_options=RobotOptions(ideal=True, slip=False),
            )
            found = record.result
            legs = "— (legs taken as L)" if correction == "first-order" else f"{found.leg_scale - scale:+.1e}"
            print(
                f"| {surface} | {correction} | {100 * abs(found.e_d - e_d) / abs(e_d - 1):.2f} | "
                f"{100 * abs(found.e_b - e_b) / abs(e_b - 1):.1f} | {legs} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
