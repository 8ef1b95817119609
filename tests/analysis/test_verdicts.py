"""Verdicts as values: their outcome computed from their estimates, and lined up across plants."""

from __future__ import annotations

from dataclasses import replace

import pytest

from rlsdrive.analysis.plant_verdicts import PlantVerdicts, VerdictRow
from rlsdrive.analysis.stats import Estimate
from rlsdrive.analysis.summary import METRICS, Comparison, MethodResult
from rlsdrive.analysis.verdicts import (
    Kind,
    Outcome,
    Question,
    Verdict,
    against_feedback,
    against_static,
    comparison_verdicts,
)
from rlsdrive.paths import thesis_path
from rlsdrive.report.tables import tracking_line
from rlsdrive.run.methods import Method
from rlsdrive.sim.robot import PlantKind

POSITION = "mean_position_error_m"


def _e(mean: float, half: float = 0.01) -> Estimate:
    return Estimate(mean, (mean - half, mean + half))


def _comparison(errors: dict[Method, Estimate | None], surface: str = "cement") -> Comparison:
    """A comparison of no runs whose mean position errors (true and measured) are `errors`."""
    results = {}
    for method, error in errors.items():
        stats: dict[str, Estimate | None] = dict.fromkeys(METRICS)
        stats[POSITION] = error
        results[(surface, method)] = MethodResult(surface, method, (), (), (), dict(stats), dict(stats))
    return Comparison(thesis_path(), 3, 0, (surface,), tuple(errors), results)


@pytest.mark.parametrize(
    ("ours", "theirs", "outcome"),
    [
        (_e(0.02), _e(0.05), Outcome.BETTER),
        (_e(0.05), _e(0.02), Outcome.WORSE),
        (_e(0.02), _e(0.025), Outcome.TIED),
    ],
)
def test_the_outcome_is_the_intervals_apart_or_not(
    ours: Estimate, theirs: Estimate, outcome: Outcome
) -> None:
    assert Outcome.of_errors(ours, theirs) is outcome
    verdict = Verdict(
        "cement", Question.FEEDBACK, Method.RLS, Method.FEEDBACK, Kind.TRUE, POSITION, ours, theirs
    )
    assert verdict.outcome is outcome  # computed from the estimates, never stored beside them


def test_a_paired_ratio_decides_instead_of_the_intervals() -> None:
    ours, theirs = _e(0.05, 0.04), _e(0.06, 0.04)  # the intervals overlap
    verdict = Verdict(
        "cement", Question.TRACKING, Method.PURSUIT_RLS, Method.PURSUIT, Kind.TRUE, "cross_track_rms_m",
        ours, theirs, ratio=Estimate(1.2, (1.1, 1.3)), paired=3,
    )  # fmt: skip
    assert verdict.outcome is Outcome.BETTER
    assert Outcome.of_ratio(Estimate(0.9, (0.8, 0.95))) is Outcome.WORSE
    assert Outcome.of_ratio(Estimate(1.0, (0.9, 1.1))) is Outcome.TIED


@pytest.mark.parametrize(
    ("ratio", "words"),
    [
        (Estimate(1.2, (1.1, 1.3)), "1.20x [1.10, 1.30] (pursuit-rls's smaller; 3 paired seeds)"),
        (Estimate(0.97, (0.96, 0.98)), "0.97x [0.96, 0.98] (pursuit-rls's larger; 3 paired seeds)"),
        (Estimate(1.01, (0.9, 1.1)), "1.01x [0.90, 1.10] (pursuit-rls's not told apart; 3 paired seeds)"),
    ],
)
def test_a_tracking_verdict_reads_as_the_ratio_it_is(ratio: Estimate, words: str) -> None:
    """The ratio is the baseline's over the method's, so the sentence says so, whichever side it falls."""
    verdict = Verdict(
        "cement", Question.TRACKING, Method.PURSUIT_RLS, Method.PURSUIT, Kind.TRUE, "cross_track_rms_m",
        _e(0.05), _e(0.06), ratio=ratio, paired=3,
    )  # fmt: skip
    line = tracking_line(verdict)
    assert line == f"cement: true cross-track RMS, pursuit's over pursuit-rls's: {words}"


@pytest.mark.parametrize(
    ("change", "error"),
    [
        ({"metric": "speed"}, ValueError),
        ({"baseline": Method.RLS}, ValueError),
        ({"paired": 3}, ValueError),
        ({"question": "feedback"}, TypeError),
        ({"kind": "true"}, TypeError),
    ],
)
def test_a_verdict_checks_itself(change: dict[str, object], error: type[Exception]) -> None:
    fields = {
        "surface": "cement",
        "question": Question.FEEDBACK,
        "method": Method.RLS,
        "baseline": Method.FEEDBACK,
        "kind": Kind.TRUE,
        "metric": POSITION,
        "ours": _e(0.02),
        "theirs": _e(0.05),
    }
    with pytest.raises(error):
        Verdict(**{**fields, **change})  # type: ignore[arg-type]


def test_the_best_static_calibration_is_the_baseline_and_adaptive_methods_are_judged() -> None:
    comparison = _comparison(
        {
            Method.UMBMARK: _e(0.10),
            Method.UMBMARK_SCALED: _e(0.08),
            Method.FEEDBACK: _e(0.03),
            Method.RLS: _e(0.02),
        }
    )
    (static,) = against_static(comparison, "cement")
    assert (static.method, static.baseline, static.outcome) == (
        Method.RLS,
        Method.UMBMARK_SCALED,
        Outcome.BETTER,
    )
    (feedback,) = against_feedback(comparison, "cement", "measured")
    assert (feedback.kind, feedback.outcome) == (Kind.MEASURED, Outcome.TIED)
    assert len(comparison_verdicts(comparison)) == 4  # static and feedback, true and measured


def test_plants_that_agree_flag_nothing() -> None:
    errors = {Method.FEEDBACK: _e(0.03), Method.RLS: _e(0.02)}
    table = PlantVerdicts.of(
        {PlantKind.REFERENCE: _comparison(errors), PlantKind.COMPILED: _comparison(errors)}
    )
    assert len(table.rows) == 2 and table.differing == ()
    assert table.to_json_dict()["differing"] == 0


def test_plants_that_disagree_are_flagged() -> None:
    """The negative control: the same comparison, one plant's rls error perturbed (worse, then missing)."""
    same = {Method.FEEDBACK: _e(0.03), Method.RLS: _e(0.025)}
    for other, outcome in ((_e(0.06), Outcome.WORSE), (None, None)):
        changed = _comparison({**same, Method.RLS: other})
        table = PlantVerdicts.of({PlantKind.REFERENCE: _comparison(same), PlantKind.COMPILED: changed})
        assert [row.differs for row in table.rows] == [True, True]
        calls = [None if v is None else v.outcome for v in table.rows[0].verdicts]
        assert calls == [Outcome.TIED, outcome]
        assert all(row["differs"] for row in table.to_json_dict()["rows"])


def test_a_changed_baseline_is_a_different_verdict() -> None:
    """The same outcome against another best static calibration still differs: it says something else."""
    one = {Method.UMBMARK: _e(0.10), Method.UMBMARK_SCALED: _e(0.08), Method.RLS: _e(0.02)}
    other = {**one, Method.UMBMARK: _e(0.07)}
    table = PlantVerdicts.of({PlantKind.REFERENCE: _comparison(one), PlantKind.COMPILED: _comparison(other)})
    assert {v.outcome for row in table.rows for v in row.verdicts if v} == {Outcome.BETTER}
    assert all(row.differs for row in table.rows)


def test_the_table_checks_itself() -> None:
    comparison = _comparison({Method.FEEDBACK: _e(0.03), Method.RLS: _e(0.02)})
    with pytest.raises(ValueError, match="two plants or more"):
        PlantVerdicts.of({PlantKind.REFERENCE: comparison})
    verdict = comparison_verdicts(comparison)[0]
    with pytest.raises(ValueError, match="one verdict"):
        PlantVerdicts((PlantKind.REFERENCE, PlantKind.COMPILED), (VerdictRow(verdict.key, (verdict,)),))
    with pytest.raises(ValueError, match="only"):
        VerdictRow(replace(verdict.key, surface="ice"), (verdict, verdict))
