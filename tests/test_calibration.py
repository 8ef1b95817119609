import math

import pytest

from rlsdrive.calibration import umbmark_correction

INCH = 1.0  # the public vector is in inches; the formulas are unit-free
CW = list(zip([2.5, -0.5, -2, 3, 0], [3.5, 4.5, 4, 3.5, 3.5], strict=True))
CCW = list(zip([-2.5, -4.5, -4, -4.5, -4], [-1.5, -1.5, -0.5, -2, -2], strict=True))


def test_the_public_test_vector() -> None:
    r = umbmark_correction(CW, CCW, side=30 * INCH, wheelbase=8.5 * INCH)
    assert math.degrees(r.alpha) == pytest.approx(1.575634, abs=1e-6)
    assert math.degrees(r.beta) == pytest.approx(-2.148592, abs=1e-6)
    assert r.e_d == pytest.approx(0.989432, abs=1e-6)
    assert r.e_b == pytest.approx(1.017819, abs=1e-6)
    assert r.c_l == pytest.approx(1.005312, abs=1e-6)
    assert r.c_r == pytest.approx(0.994688, abs=1e-6)
    assert r.e_max_syst == pytest.approx(4.178516, abs=1e-6)
    assert (r.c_l + r.c_r) / 2 == pytest.approx(1.0)  # UMBmark keeps the mean diameter
    p = r.params
    assert (p.alpha, p.beta) == (r.c_r, r.c_l)
    assert (p.gamma, p.psi) == pytest.approx((r.c_r / r.e_b, r.c_l / r.e_b))


def _mistaken(variant: str) -> tuple[float, float]:
    """E_d and E_b as the known buggy public implementations compute them."""
    side, half = 30.0, 4.25
    x_cw = sum(x for x, _ in CW) / 5
    x_ccw = sum(x for x, _ in CCW) / 5
    alpha = (x_cw + x_ccw) / (-4 * side)
    beta = (x_cw - x_ccw) / (-4 * side)
    if variant == "swapped":
        alpha, beta = beta, alpha
    sin_arg = math.degrees(beta) / 2 if variant == "degrees" else beta / 2
    radius = (side / 2) / math.sin(sin_arg)
    e_d = (radius + half) / (radius - half)
    e_b = math.pi / (math.pi - alpha) if variant == "pi" else (math.pi / 2) / (math.pi / 2 - alpha)
    return e_d, e_b


@pytest.mark.parametrize("variant", ["degrees", "pi", "swapped"])
def test_each_known_mistake_gives_a_different_answer(variant: str) -> None:
    ours = umbmark_correction(CW, CCW, 30.0, 8.5)
    e_d, e_b = _mistaken(variant)
    assert abs(e_d - ours.e_d) > 1e-4 or abs(e_b - ours.e_b) > 1e-4


def test_straight_legs_give_equal_wheels_exactly() -> None:
    r = umbmark_correction([(0.1, 0.2)], [(0.1, -0.2)], side=4.0, wheelbase=0.28)
    assert r.beta == 0.0
    assert r.radius == math.inf
    assert r.e_d == 1.0 and r.c_l == 1.0 and r.c_r == 1.0
    assert r.alpha < 0  # both ends ahead in x: the robot over-turns
    assert r.e_b < 1.0


def test_signs_follow_the_frame() -> None:
    # Legs curving left (right wheel larger) put the CW end at -x and the CCW end at +x.
    r = umbmark_correction([(-0.2, 0.0)], [(0.2, 0.0)], side=4.0, wheelbase=0.28)
    assert r.beta > 0 and r.e_d > 1 and r.c_r > 1 > r.c_l


@pytest.mark.parametrize(
    ("cw", "ccw", "side", "message"),
    [
        ([], [(0.0, 0.0)], 4.0, "no clockwise runs"),
        ([(0.0, 0.0)], [], 4.0, "no counter-clockwise runs"),
        ([(math.nan, 0.0)], [(0.0, 0.0)], 4.0, "clockwise run 0: .* not finite"),
        ([(0.0, 0.0)], [(0.0, math.inf)], 4.0, "counter-clockwise run 0"),
        ([(0.0, 0.0)], [(0.0, 0.0)], 0.0, "side must be > 0"),
        ([(-20.0, 0.0)], [(-20.0, 0.0)], 4.0, "beyond UMBmark's reach"),
    ],
)
def test_degenerate_input_is_refused(
    cw: list[tuple[float, float]], ccw: list[tuple[float, float]], side: float, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        umbmark_correction(cw, ccw, side, 0.28)
