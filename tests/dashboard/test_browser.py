"""The dashboard in a real browser (Debian's Chromium through Playwright): show, run, stop, refuse."""

from __future__ import annotations

import json
import struct
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Browser, Page

from rlsdrive.bench.session import fake_bench
from rlsdrive.cli import main
from rlsdrive.dashboard.operator import HEARTBEAT_TIMEOUT, STOP_REASON
from rlsdrive.dashboard.targets import BenchTarget
from rlsdrive.hw import x80_protocol
from rlsdrive.run.record import RunRecord
from rlsdrive.settings import ExperimentConfig
from tests.dashboard.browser import choose, chromium, open_page, served, simulator

SHORT_PATH = "x,y\n0,0\n0.5,0\n0.5,0.5\n"


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with chromium() as browser:
        yield browser


def _lines_without_start_time(file: Path) -> list[dict[str, object]]:
    lines = [json.loads(line) for line in file.read_text().splitlines()]
    lines[0].pop("started_at")
    return lines


def _wait_end(page: Page, run: int = 1, timeout_s: float = 60.0) -> None:
    page.wait_for_function(
        f"document.getElementById('message').textContent.startsWith('run {run} ended')",
        timeout=timeout_s * 1000,
    )
    assert page.is_visible("#result")


def _status(page: Page) -> str:
    return page.inner_text("#status")


def test_a_run_shows_a_moving_pose_and_its_record_is_rlsdrive_runs(browser: Browser, tmp_path: Path) -> None:
    with served(simulator(speed=20.0), tmp_path / "dash") as server:
        page = open_page(browser, server)
        choose(page, "rls", "carpet", seed=3)
        page.click("#start")
        seen: set[str] = set()
        deadline = time.monotonic() + 30.0
        while len(seen) < 5 and time.monotonic() < deadline:
            seen.add(page.inner_text("#mx") + page.inner_text("#my") + page.inner_text("#mh"))
            time.sleep(0.05)
        assert len(seen) >= 5, f"the live pose did not change: {seen}"
        _wait_end(page)
        shown_x = page.inner_text("#mx")
        assert len(shown_x.split(".")[1]) == 3  # to the mm
        assert len(page.inner_text("#mh").split(".")[1]) == 2  # to 0.01 deg
        assert page.locator("#errors tbody tr").count() == 14  # the thesis path's waypoints 1..14
        assert page.inner_text("#alpha") != "–"
        links = page.eval_on_selector_all("#files a", "links => links.map(a => a.getAttribute('href'))")
        assert {link.rsplit("/", 1)[1] for link in links} >= {
            "record.jsonl",
            "run.xlsx",
            "run.mcap",
            "trajectory.png",
            "errors.png",
            "estimates.png",
        }
        record_url = next(link for link in links if link.endswith("record.jsonl"))
        downloaded = page.request.get(server.url.split("/?")[0] + record_url)
        assert downloaded.ok
        page.screenshot(path=str(tmp_path / "dashboard.png"), full_page=True)
        assert (tmp_path / "dashboard.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (
        main(["run", "--method", "rls", "--surface", "carpet", "--seed", "3", "--out", str(tmp_path / "cli")])
        == 0
    )
    dashboard = tmp_path / "dash" / "run-1" / "record.jsonl"
    assert downloaded.body() == dashboard.read_bytes()
    assert _lines_without_start_time(dashboard) == _lines_without_start_time(
        tmp_path / "cli" / "record.jsonl"
    )
    assert RunRecord.load(dashboard).end == "completed"


def test_stop_halts_the_robot_and_it_stays_halted_until_rearmed(browser: Browser, tmp_path: Path) -> None:
    target = simulator(speed=1.0)
    with served(target, tmp_path) as server:
        page = open_page(browser, server)
        choose(page, "feedback", "cement", seed=1)
        page.click("#start")
        page.wait_for_function("Number(document.getElementById('t').textContent) > 1.0")
        clicked = time.monotonic()
        page.click("#stop")
        _wait_end(page)
        assert "HALTED: operator stop" in _status(page)
        assert target.halted == STOP_REASON
        stopped = target.stopped_at()
        assert stopped is not None and stopped >= clicked  # the wheels were zeroed after the click
        record = RunRecord.load(tmp_path / "run-1" / "record.jsonl")
        assert record.end is not None and record.end.startswith("HaltedError")
        assert page.is_disabled("#start")  # latched: the page offers no Start
        page.evaluate("send({type: 'start', method: 'feedback', floor: 'cement', path: 'thesis', seed: 2})")
        page.wait_for_function("document.getElementById('message').textContent.includes('refused')")
        assert "re-arm" in page.inner_text("#message")
        assert not (tmp_path / "run-2").exists()
        page.click("#rearm")
        page.wait_for_function("document.getElementById('status').textContent === 'ready'")
        assert target.halted is None and page.is_enabled("#start")


def test_a_second_start_from_another_tab_is_refused(browser: Browser, tmp_path: Path) -> None:
    target = simulator(speed=2.0)
    with served(target, tmp_path) as server:
        first, second = open_page(browser, server), open_page(browser, server)
        choose(first, "rls", "plywood", seed=0)
        first.click("#start")
        second.wait_for_function("document.getElementById('status').textContent.startsWith('running')")
        assert second.is_disabled("#start")
        second.evaluate("send({type: 'start', method: 'rls', floor: 'plywood', path: 'thesis', seed: 5})")
        second.wait_for_function("document.getElementById('message').textContent.includes('refused')")
        assert "run 1 is going" in second.inner_text("#message")
        second.click("#stop")  # any tab may stop
        _wait_end(first)
        assert target.halted == STOP_REASON
        assert not (tmp_path / "run-2").exists()


def test_closing_the_page_halts_the_robot_within_the_heartbeat_window(
    browser: Browser, tmp_path: Path
) -> None:
    target = simulator(speed=1.0)
    with served(target, tmp_path) as server:
        page = open_page(browser, server)
        choose(page, "rls", "carpet", seed=2)
        page.click("#start")
        page.wait_for_function("Number(document.getElementById('t').textContent) > 0.5")
        closed = time.monotonic()
        page.close()
        server.dashboard.operator.wait(10.0)
        assert target.halted is not None
        stopped = target.stopped_at()
        assert stopped is not None and stopped - closed < HEARTBEAT_TIMEOUT


def test_an_uploaded_path_runs_and_stop_halts_the_fake_bench(browser: Browser, tmp_path: Path) -> None:
    """The fake bench through the real drivers: an uploaded short path runs to its end; then a Stop
    reaches the fake X80Pro as zero-velocity datagrams and latches the driver."""
    (tmp_path / "short.csv").write_text(SHORT_PATH)
    with fake_bench("cement", 0, signals=False) as session:
        target = BenchTarget(session, "cement", ExperimentConfig(), "fake bench")
        with served(target, tmp_path / "dash") as server:
            page = open_page(browser, server)
            page.set_input_files("#upload", str(tmp_path / "short.csv"))
            page.wait_for_function("document.getElementById('message').textContent.includes('3 waypoints')")
            choose(page, "rls", "cement", seed=0)
            page.click("#start")
            _wait_end(page)
            assert "completed" in page.inner_text("#message")
            assert len(RunRecord.load(tmp_path / "dash" / "run-1" / "record.jsonl").waypoints) == 3
            page.select_option("#path", "thesis")
            page.click("#start")
            page.wait_for_function("document.getElementById('alpha').textContent !== '–'", timeout=30_000)
            clicked = time.monotonic()
            page.click("#stop")
            _wait_end(page, run=2)
            assert session.drive.halted == STOP_REASON
            assert "HALTED" in _status(page)
            assert session.fake is not None
            stops = [
                t
                for t, frame in session.fake.x80.frames(x80_protocol.DID_VELOCITY_ALL)
                if t >= clicked and struct.unpack_from("<2h", frame.data, 0) == (0, 0)
            ]
            assert stops, "no zero-velocity datagram reached the fake X80Pro after the click"
