import math

import pytest

from rlsdrive.calibration import leg_lengths, square_corners, umbmark_correction, umbmark_exact
from rlsdrive.datatypes import KinematicParams

INCH = 1.0  # the public vector is in inches; the formulas are unit-free
CW = list(zip([2.5, -0.5, -2, 3, 0], [3.5, 4.5, 4, 3.5, 3.5], strict=True))
CCW = list(zip([-2.5, -4.5, -4, -4.5, -4], [-1.5, -1.5, -0.5, -2, -2], strict=True))


def test_the_public_test_vector() -> None:
    r = umbmark_correction(CW, CCW, side=30 * INCH, wheel_separation=8.5 * INCH)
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
    r = umbmark_correction([(0.1, 0.2)], [(0.1, -0.2)], side=4.0, wheel_separation=0.28)
    assert r.beta == 0.0
    assert r.radius == math.inf
    assert r.e_d == 1.0 and r.c_l == 1.0 and r.c_r == 1.0
    assert r.alpha < 0  # both ends ahead in x: the robot over-turns
    assert r.e_b < 1.0


def test_signs_follow_the_frame() -> None:
    # Legs curving left (right wheel larger) put the CW end at -x and the CCW end at +x.
    r = umbmark_correction([(-0.2, 0.0)], [(0.2, 0.0)], side=4.0, wheel_separation=0.28)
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


# UMBMARK.md's round-trip table: L = 4 m, b = 0.34 m, exact arcs, one run each way.
TABLE = [
    (1.000, 1.010, (-0.122419, -0.128269), (-0.122419, +0.128269)),
    (1.002, 1.000, (-0.181057, -0.198951), (+0.194345, -0.176865)),
    (1.002, 1.010, (-0.293593, -0.337811), (+0.062942, -0.060080)),
]


@pytest.mark.parametrize(("e_d", "e_b", "cw", "ccw"), TABLE)
def test_the_exact_square_model_reproduces_the_round_trip_table(
    e_d: float, e_b: float, cw: tuple[float, float], ccw: tuple[float, float]
) -> None:
    for direction, end in (("cw", cw), ("ccw", ccw)):
        corners = square_corners(direction, e_d, e_b, 4.0, 0.34)
        assert len(corners) == 6
        assert (corners[-1].x, corners[-1].y) == pytest.approx(end, abs=1e-6)


@pytest.mark.parametrize(("e_d", "e_b", "cw", "ccw"), TABLE)
def test_the_exact_solution_recovers_the_table_truth(
    e_d: float, e_b: float, cw: tuple[float, float], ccw: tuple[float, float]
) -> None:
    exact = umbmark_exact([cw], [ccw], 4.0, 0.34)
    first = umbmark_correction([cw], [ccw], 4.0, 0.34)
    # Only the table's six-decimal rounding is left, where first order misses by up to 8 %.
    assert exact.e_d == pytest.approx(e_d, abs=2e-8)
    assert exact.e_b == pytest.approx(e_b, abs=2e-8)
    assert abs(first.e_b - e_b) > 1e-4 or abs(first.e_d - e_d) > 1e-6
    assert exact.leg_scale == 1.0
    assert (exact.cg_cw, exact.cg_ccw, exact.e_max_syst) == (first.cg_cw, first.cg_ccw, first.e_max_syst)


Ends = tuple[list[tuple[float, float]], list[tuple[float, float]], float]


def _ends(e_d: float, e_b: float, scale: float, driven_with: KinematicParams | None = None) -> Ends:
    cw = square_corners("cw", e_d, e_b, 4.0, 0.28, scale=scale, driven_with=driven_with)
    ccw = square_corners("ccw", e_d, e_b, 4.0, 0.28, scale=scale, driven_with=driven_with)
    legs = leg_lengths(cw) + leg_lengths(ccw)
    return [(cw[-1].x, cw[-1].y)], [(ccw[-1].x, ccw[-1].y)], sum(legs) / len(legs)


def test_measured_legs_give_the_scale_and_keep_e_b_right() -> None:
    # Wheels 3.6 % larger than nominal: legs 3.6 % longer, the same turns.
    cw, ccw, legs = _ends(1.003, 1.05, 1.036)
    exact = umbmark_exact(cw, ccw, 4.0, 0.28, leg_length=legs)
    assert exact.leg_scale == pytest.approx(1.036, abs=1e-9)
    assert (exact.e_d, exact.e_b) == pytest.approx((1.003, 1.05), abs=1e-9)
    unscaled = umbmark_exact(cw, ccw, 4.0, 0.28)  # legs taken as 4 m: E_b comes out wrong
    assert abs(unscaled.e_b - 1.05) > 1e-3
    # The params keep the mean diameter, as UMBmark does.
    assert (exact.params.alpha + exact.params.beta) / 2 == pytest.approx(1.0)


def test_squares_driven_with_a_correction_give_the_robots_own_errors() -> None:
    first = umbmark_exact(*_ends(1.004, 1.04, 1.0)[:2], 4.0, 0.28)
    cw, ccw, legs = _ends(1.004, 1.04, 1.0, driven_with=first.params)
    assert max(math.hypot(*cw[0]), math.hypot(*ccw[0])) < 1e-9  # closed squares
    again = umbmark_exact(cw, ccw, 4.0, 0.28, leg_length=legs, driven_with=first.params)
    assert (again.e_d, again.e_b) == pytest.approx((1.004, 1.04), abs=1e-9)
    residual = umbmark_correction(cw, ccw, 4.0, 0.28)  # first order: what is left, nothing
    assert (residual.e_d, residual.e_b) == pytest.approx((1.0, 1.0), abs=1e-9)


def test_exact_solution_refuses_bad_input() -> None:
    with pytest.raises(ValueError, match="leg_length must be > 0"):
        umbmark_exact([(0.0, 0.0)], [(0.0, 0.0)], 4.0, 0.28, leg_length=-1.0)
    with pytest.raises(ValueError, match="no clockwise runs"):
        umbmark_exact([], [(0.0, 0.0)], 4.0, 0.28)
    with pytest.raises(ValueError, match="direction"):
        square_corners("up", 1.0, 1.0, 4.0, 0.28)
    with pytest.raises(ValueError, match="a start and four corners, got 3"):
        leg_lengths(square_corners("cw", 1.0, 1.0, 4.0, 0.28)[:3])
