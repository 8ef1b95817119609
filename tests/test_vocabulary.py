"""One vocabulary: "seed" is a random seed, the thesis is "the thesis" (issue 27).

Every text a user or a reader meets (the package's sources with their docstrings, comments,
help and messages; the dashboard's page; the benchmarks; docs/ and README.md) is searched for
the phrases that named the thesis "the seed"; a random seed ("--seed 3", "seeds 0..199", "the
seed as an int") is not one of them.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

THESIS_AS_SEED = re.compile(
    r"""
      \bthe\s+(?:\#\s*)?seed\b(?![s_])      # the seed's table, as the seed did, of the seed (line breaks too)
    | \bseed's\b                            # seed's plain RLS
    | (?<=\s)\(seed(?::\s|\s+\d+\.\d|\))   # (seed: 0.99), (seed 3.6.1), (seed); not f(seed: int)
    | \bseed\s+(?:target|figures|paper|lab|tables?)\b
    """,
    re.IGNORECASE | re.VERBOSE,
)
"""Phrases that call the thesis "the seed"."""

RANDOM_SEED = re.compile(r"\bthe\s+seed\s+as\s+an\s+int\b", re.IGNORECASE)
"""Phrases the pattern above would catch that do mean a random seed (the allow-list)."""

QUOTED = re.compile(r"^.*#\s*quoted: .*$", re.MULTILINE)
"""A line that quotes the old words on purpose says so (``# quoted: why``), as
benchmarks/same_results.py does for the output of the revisions before issue 27."""

SUFFIXES = {".py", ".js", ".html", ".css", ".md", ".toml"}


def _texts() -> list[Path]:
    sources = [p for p in sorted((ROOT / "src").rglob("*")) if p.suffix in SUFFIXES and p.is_file()]
    benchmarks = sorted((ROOT / "benchmarks").glob("*.py"))  # their output is read too
    return [*sources, *benchmarks, *sorted((ROOT / "docs").rglob("*.md")), ROOT / "README.md"]


def thesis_as_seed(text: str) -> list[tuple[int, str]]:
    """Return (line, phrase and what follows) of every place in `text` that calls the thesis "the seed"."""
    allowed = [m.span() for m in RANDOM_SEED.finditer(text)] + [m.span() for m in QUOTED.finditer(text)]
    return [
        (text.count("\n", 0, m.start()) + 1, " ".join(text[m.start() : m.end() + 30].split()))
        for m in THESIS_AS_SEED.finditer(text)
        if not any(start <= m.start() < end for start, end in allowed)
    ]


def _places() -> dict[str, list[tuple[int, str]]]:
    out = {}
    for file in _texts():
        found = thesis_as_seed(file.read_text(encoding="utf-8"))
        if found:
            out[file.relative_to(ROOT).as_posix()] = found
    return out


@pytest.mark.parametrize(
    "text",
    [
        "The seed's method",
        "as the\n    seed did",
        "Regularisation (seed: 0.01).",
        "over a segment (seed 3.6.1)",
        "unsigned, no gate (the seed)",
        "no seed target for surface",
        "| seed's plain RLS |",
        "Hypothesis 2 of the seed (SPEC §4)",
        "# not in the seed: the tyres",
        "has no seed figures to calibrate against",
    ],
)
def test_a_phrase_that_calls_the_thesis_the_seed_is_found(text: str) -> None:
    assert len(thesis_as_seed(text)) == 1


@pytest.mark.parametrize(
    "text",
    [
        "--seed 3",
        "seeds 0..199 of `compare`",
        "run k uses the simulator seed ``seed + k``",
        "(None where a run has none), the seed as an int",
        "seed 0, 5 + 5 squares",
        "the same seeds, hence the same perturbations",
        "`SimulatedRobot(surface, seed)` draws the floor field",
        "(seed 0 of the dropout scenario)",
        "thesis_figures(surface, method)",
        "THESIS_FLOORS",
        "def check_seed_range(seed: int, runs: int)",
        "random.Random(seed)",
        '("`rls` (the seed)", "`rls` (the thesis)"),  # quoted: the output before',
    ],
)
def test_a_random_seed_is_not_the_thesis(text: str) -> None:
    assert thesis_as_seed(text) == []


def test_nothing_a_reader_meets_calls_the_thesis_the_seed() -> None:
    assert _places() == {}
