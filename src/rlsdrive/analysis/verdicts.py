"""The comparison's verdicts as values: which method came out better, worse or not told apart, against what.

A `Verdict` holds the two estimates it was read from and computes its
`Outcome` from them (the 95 % intervals apart, or a paired ratio's interval
leaving 1 out), so that a verdict cannot say what its numbers do not; the
report's sentences are rendered from it (`rlsdrive.report.tables`), and two
comparisons' verdicts are told apart by their outcomes, not by their text
(`rlsdrive.analysis.plant_verdicts`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rlsdrive.analysis.stats import Estimate, bootstrap_ci, mean_ci
from rlsdrive.analysis.summary import METRICS, Comparison
from rlsdrive.run.methods import Method, tracking_reference

__all__ = [
    "Kind",
    "Outcome",
    "Question",
    "Verdict",
    "VerdictKey",
    "against_feedback",
    "against_nominal_tracker",
    "against_static",
    "comparison_verdicts",
    "increments_against_rls",
]


class Outcome(StrEnum):
    """How a method came out against its baseline: better or worse only where the evidence says so."""

    BETTER = "better"
    TIED = "not told apart"
    WORSE = "worse"

    @classmethod
    def of_errors(cls, ours: Estimate, theirs: Estimate) -> Outcome:
        """Return the outcome of an error (lower is better): better or worse only with the intervals apart."""
        if ours.ci95[1] < theirs.ci95[0]:
            return cls.BETTER
        if theirs.ci95[1] < ours.ci95[0]:
            return cls.WORSE
        return cls.TIED

    @classmethod
    def of_ratio(cls, ratio: Estimate) -> Outcome:
        """Return the outcome of a ratio baseline / ours (> 1: ours lower): apart from 1, or tied."""
        if ratio.ci95[0] > 1.0:
            return cls.BETTER
        if ratio.ci95[1] < 1.0:
            return cls.WORSE
        return cls.TIED


class Question(StrEnum):
    """What a verdict compares: each adaptive method against a baseline the report names."""

    STATIC = "static"
    FEEDBACK = "feedback"
    TRACKING = "tracking"
    INCREMENTS = "increments"

    @property
    def description(self) -> str:
        """The question in words: ``against the best static calibration`` ..."""
        return _QUESTIONS[self]


_QUESTIONS = {
    Question.STATIC: "against the best static calibration",
    Question.FEEDBACK: "against feedback",
    Question.TRACKING: "against the nominal tracker",
    Question.INCREMENTS: "against rls",
}


class Kind(StrEnum):
    """What the errors are of: what the simulated sensors saw, or what the robot really did."""

    TRUE = "true"
    MEASURED = "measured"


@dataclass(frozen=True, slots=True, order=True)
class VerdictKey:
    """What a verdict is about, the same on every plant: floor, question, kind, metric and method."""

    surface: str
    question: Question
    kind: Kind
    metric: str
    method: str

    def label(self) -> str:
        """Return the key in a few words: ``cement: rls against feedback (true mean_position_error_m)``."""
        return f"{self.surface}: {self.method} {self.question.description} ({self.kind} {self.metric})"


@dataclass(frozen=True, slots=True)
class Verdict:
    """One method against its baseline on one floor: the estimates it is read from, its outcome computed.

    `ours` and `theirs` are the method's and the baseline's mean `metric`
    (`kind`) with their 95 % intervals; `ratio`, where given, is the paired
    ratio baseline / ours of the means over the `paired` seeds both completed,
    and decides the outcome instead of the two intervals.
    """

    surface: str
    question: Question
    method: Method
    baseline: Method
    kind: Kind
    metric: str
    ours: Estimate
    theirs: Estimate
    ratio: Estimate | None = None
    paired: int = 0

    def __post_init__(self) -> None:
        if self.metric not in METRICS:
            raise ValueError(f"Verdict.metric must be one of results.json's metrics, got {self.metric!r}")
        if self.method == self.baseline:
            raise ValueError(f"a verdict compares two methods, got {self.method} against itself")
        if (self.ratio is None) != (self.paired == 0) or self.paired < 0:
            raise ValueError(f"a paired ratio comes with its paired seeds (> 0), got {self.paired}")
        if not isinstance(self.question, Question) or not isinstance(self.kind, Kind):
            raise TypeError("a verdict's question and kind are a Question and a Kind, not strings")

    @property
    def outcome(self) -> Outcome:
        """Better, worse or not told apart: from the paired ratio where there is one, else the intervals."""
        if self.ratio is not None:
            return Outcome.of_ratio(self.ratio)
        return Outcome.of_errors(self.ours, self.theirs)

    @property
    def change_pct(self) -> float:
        """The method's mean against the baseline's, in % of the baseline's (< 0: lower)."""
        return (self.ours.mean - self.theirs.mean) / self.theirs.mean * 100.0

    @property
    def key(self) -> VerdictKey:
        """What this verdict is about, whatever it says: the same key on another plant."""
        return VerdictKey(self.surface, self.question, self.kind, self.metric, str(self.method))

    @property
    def call(self) -> tuple[Outcome, str]:
        """What the verdict says: its outcome and the baseline it is against (the best static one may
        change from one plant to another)."""
        return self.outcome, str(self.baseline)

    def to_dict(self) -> dict[str, Any]:
        """Return the verdict as plants.json holds it (docs/results.md)."""
        return {
            "outcome": str(self.outcome),
            "baseline": str(self.baseline),
            "ours": self.ours.to_dict(),
            "theirs": self.theirs.to_dict(),
            "ratio": None if self.ratio is None else self.ratio.to_dict(),
            "paired": self.paired,
        }


POSITION = "mean_position_error_m"
ORIENTATION = "mean_orientation_error_deg"
CROSS_TRACK = "cross_track_rms_m"


def _stats(comparison: Comparison, surface: str, kind: Kind, metric: str) -> dict[Method, Estimate | None]:
    return {m: getattr(comparison.result(surface, m), str(kind))[metric] for m in comparison.methods}


def _against(
    comparison: Comparison, surface: str, kind: Kind, question: Question, best: Method
) -> list[Verdict]:
    """Each adaptive method with completed runs against `best` on the mean position error."""
    stats = _stats(comparison, surface, kind, POSITION)
    base = stats[best]
    assert base is not None
    return [
        Verdict(surface, question, m, best, kind, POSITION, ours, base)
        for m, ours in stats.items()
        if m.adapts and ours is not None and m != best
    ]


def against_static(comparison: Comparison, surface: str, kind: Kind | str = Kind.TRUE) -> list[Verdict]:
    """Return each adaptive method against the best static calibration on this floor (mean position error).

    The best static calibration is the calibrated method that does not adapt
    with the lowest mean position error; none when no such method completed runs.
    """
    kind = Kind(kind)
    stats = _stats(comparison, surface, kind, POSITION)
    static = {m: e for m, e in stats.items() if m.calibrated and not m.adapts and e is not None}
    if not static:
        return []
    best = min(static, key=lambda m: static[m].mean)
    return _against(comparison, surface, kind, Question.STATIC, best)


def against_feedback(comparison: Comparison, surface: str, kind: Kind | str = Kind.TRUE) -> list[Verdict]:
    """Return each adaptive method against plain feedback (the nominal model, re-planned from every
    reading) on this floor: adaptation's own share, with the same feedback around it."""
    kind = Kind(kind)
    if _stats(comparison, surface, kind, POSITION).get(Method.FEEDBACK) is None:
        return []
    return _against(comparison, surface, kind, Question.FEEDBACK, Method.FEEDBACK)


def _per_seed(comparison: Comparison, surface: str, method: Method, metric: str) -> dict[int, float]:
    result = comparison.result(surface, method)
    out = {}
    for record, metrics in zip(result.records, result.metrics, strict=True):
        value = None if metrics.true is None else metrics.true.scalars().get(metric)
        if value is not None and record.header.seed is not None:
            out[record.header.seed] = value
    return out


def against_nominal_tracker(comparison: Comparison, surface: str) -> list[Verdict]:
    """Return each adapted tracker's true cross-track RMS against its controller's with the nominal model
    (`tracking_reference`) on the same seeds: the ratio nominal / adapted of the means (> 1: adaptation
    helps), a paired bootstrap 95 % CI."""
    verdicts = []
    for method in comparison.methods:
        reference = tracking_reference(method)
        if not method.tracks or method == reference or reference not in comparison.methods:
            continue
        nominal = _per_seed(comparison, surface, reference, CROSS_TRACK)
        ours = _per_seed(comparison, surface, method, CROSS_TRACK)
        common = sorted(set(ours) & set(nominal))
        if not common:
            continue
        mine = np.array([ours[k] for k in common])
        theirs = np.array([nominal[k] for k in common])

        def ratio(
            idx: NDArray[np.intp], mine: NDArray[np.float64] = mine, theirs: NDArray[np.float64] = theirs
        ) -> NDArray[np.float64]:
            return theirs[idx].mean(axis=-1) / mine[idx].mean(axis=-1)  # type: ignore[no-any-return]

        verdicts.append(
            Verdict(
                surface,
                Question.TRACKING,
                method,
                reference,
                Kind.TRUE,
                CROSS_TRACK,
                mean_ci(mine.tolist()),
                mean_ci(theirs.tolist()),
                bootstrap_ci(ratio, len(common)),
                len(common),
            )
        )
    return verdicts


def increments_against_rls(comparison: Comparison, surface: str) -> list[Verdict]:
    """Return rls-increments against rls on this floor, measured mean position and orientation errors,
    when both ran and completed runs (none otherwise)."""
    if not {Method.RLS, Method.RLS_INCREMENTS} <= set(comparison.methods):
        return []
    rls, inc = comparison.result(surface, Method.RLS), comparison.result(surface, Method.RLS_INCREMENTS)
    verdicts = []
    for metric in (POSITION, ORIENTATION):
        ours, theirs = inc.measured[metric], rls.measured[metric]
        if ours is not None and theirs is not None:
            verdicts.append(
                Verdict(
                    surface,
                    Question.INCREMENTS,
                    Method.RLS_INCREMENTS,
                    Method.RLS,
                    Kind.MEASURED,
                    metric,
                    ours,
                    theirs,
                )
            )
    return verdicts


def comparison_verdicts(comparison: Comparison) -> tuple[Verdict, ...]:
    """Return every verdict the comparison's report gives, floor by floor, in the report's order."""
    verdicts: list[Verdict] = []
    for surface in comparison.surfaces:
        verdicts += against_nominal_tracker(comparison, surface)
        for kind in Kind:
            verdicts += against_static(comparison, surface, kind)
        for kind in Kind:
            verdicts += against_feedback(comparison, surface, kind)
        verdicts += increments_against_rls(comparison, surface)
    return tuple(verdicts)
