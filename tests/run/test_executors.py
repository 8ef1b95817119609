"""Runs on a Dask cluster: the same results, bit for bit, as local processes; a lost worker costs nothing."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from rlsdrive.cli import main  # noqa: E402
from rlsdrive.paths import thesis_path  # noqa: E402
from rlsdrive.run.batch import RunSpec, run_batch  # noqa: E402
from rlsdrive.run.executors import DaskExecutor, LocalExecutor  # noqa: E402
from rlsdrive.run.methods import Method  # noqa: E402
from rlsdrive.settings import ExperimentConfig  # noqa: E402
from rlsdrive.sim.surface_presets import get_surface  # noqa: E402
from rlsdrive.studies.comparison import compare  # noqa: E402


@pytest.fixture(scope="module")
def cluster() -> Iterator[DaskExecutor]:
    with DaskExecutor(workers=2) as executor:
        yield executor


def test_a_comparison_on_a_local_cluster_equals_the_one_in_this_process(cluster: DaskExecutor) -> None:
    options = {"surfaces": ["carpet", "cement"], "methods": ["feedback", "rls"], "runs": 3, "seed": 11}
    here = compare(**options, jobs=1)  # type: ignore[arg-type]
    there = compare(**options, executor=cluster)  # type: ignore[arg-type]
    assert there.to_json_dict() == here.to_json_dict()
    for cell, result in here.results.items():
        assert [list(r.to_lines())[1:] for r in there.results[cell].records] == [
            list(r.to_lines())[1:] for r in result.records
        ]  # every line but the header (its start time)


def test_a_worker_lost_mid_campaign_costs_only_its_runs(cluster: DaskExecutor) -> None:
    specs = [
        RunSpec(Method.RLS, get_surface("plywood"), seed, thesis_path(), ExperimentConfig())
        for seed in range(10)
    ]
    expected = LocalExecutor(jobs=1).map(_lines, run_batch(specs, jobs=1))
    killed: list[str] = []

    def kill_one_worker() -> None:
        if not killed:
            worker = next(iter(cluster.client.scheduler_info()["workers"]))
            killed.append(worker)
            with contextlib.suppress(Exception):  # the worker may die before it answers
                cluster.client.run(os._exit, 1, workers=[worker], wait=False)

    got = cluster.map(_run_lines, specs, kill_one_worker)
    assert killed and got == expected


def _run_lines(spec: RunSpec) -> list[str]:
    return _lines(run_batch([spec], jobs=1)[0])


def _lines(outcome: object) -> list[str]:
    return list(outcome.to_lines())[1:]  # type: ignore[attr-defined]


def test_an_unreachable_scheduler_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["compare", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9", "--runs", "1"]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "cannot reach the Dask scheduler" in err and err.count("\n") == 1
