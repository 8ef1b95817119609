import math

import pytest
import yaml

from rlsdrive.calibration import umbmark_correction
from rlsdrive.datatypes import X80PRO, KinematicParams
from rlsdrive.ros2 import diff_drive_yaml, ros2_multipliers


def test_umbmark_corrections_map_exactly() -> None:
    result = umbmark_correction([(-0.2, -0.15)], [(0.1, 0.2)], side=4.0, wheel_separation=0.28)
    m = ros2_multipliers(result.params)
    assert m.residual == pytest.approx(0.0, abs=1e-12)
    assert (m.right_wheel_radius, m.left_wheel_radius) == pytest.approx((result.c_r, result.c_l), abs=1e-12)
    assert m.wheel_separation == pytest.approx(result.e_b, abs=1e-12)


def test_unrepresentable_parameters_report_a_residual() -> None:
    params = KinematicParams(1.02, 0.98, 0.95, 1.01)  # gamma/alpha != psi/beta
    m = ros2_multipliers(params)
    assert m.residual > 1e-3
    # The least-squares fit is no worse than the obvious exact-on-alpha-beta choice.
    naive = math.sqrt(((1.02 / 1.0 - 0.95) ** 2 + (0.98 / 1.0 - 1.01) ** 2) / 4)
    assert m.residual <= naive


def test_yaml_loads_back_with_the_numbers(tmp_path: object) -> None:
    params = KinematicParams(1.01, 0.99, 0.97, 0.95)
    m = ros2_multipliers(params)
    text = diff_drive_yaml(m, X80PRO, source="test")
    data = yaml.safe_load(text)["diff_drive_controller"]["ros__parameters"]
    assert data["wheel_radius"] == X80PRO.wheel_radius
    assert data["wheel_separation"] == X80PRO.wheel_separation
    assert data["left_wheel_radius_multiplier"] == pytest.approx(m.left_wheel_radius)
    assert data["right_wheel_radius_multiplier"] == pytest.approx(m.right_wheel_radius)
    assert data["wheel_separation_multiplier"] == pytest.approx(m.wheel_separation)
    assert "residual" in text.splitlines()[2]


@pytest.mark.parametrize("bad", [-1.0, 0.0, 0.49, 1.51, 1e300])
def test_implausible_parameters_are_refused(bad: float) -> None:
    with pytest.raises(ValueError, match=r"within the plausible \[0\.5, 1\.5\]"):
        ros2_multipliers(KinematicParams(1.0, 1.0, bad, 1.0))
    assert ros2_multipliers(KinematicParams(1.0, 1.0, 1.5, 0.5)).residual >= 0.0  # the box's edges pass
