"""One comparison per floor: feedback and RLS beat open loop clearly."""

import pytest

from rlsdrive.studies.comparison import compare

# Position errors at least halved, orientation errors cut by at least 30 %.
MARGINS = {
    "mean_position_error_m": 0.5,
    "final_position_error_m": 0.5,
    "mean_orientation_error_deg": 0.7,
    "final_orientation_error_deg": 0.7,
}


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_feedback_and_rls_beat_open_loop(surface: str) -> None:
    comparison = compare([surface], ["open-loop", "feedback", "rls"], runs=10, seed=100)
    open_loop = comparison.result(surface, "open-loop").true
    for method in ("feedback", "rls"):
        true = comparison.result(surface, method).true
        for metric, ratio in MARGINS.items():
            ours, theirs = true[metric], open_loop[metric]
            assert ours is not None and theirs is not None
            assert ours.mean < ratio * theirs.mean, (method, metric)
            assert ours.ci95[1] < theirs.ci95[0], (method, metric)  # intervals apart
        convergence = comparison.result(surface, method).measured["convergence_position_pct"]
        assert convergence is not None and convergence.mean > 50.0
