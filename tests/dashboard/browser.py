"""Debian's Chromium driven by Playwright, and a dashboard served in this process (tests and benchmarks)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from playwright.sync_api import Browser, Page, sync_playwright

from rlsdrive.dashboard.app import Dashboard, Server
from rlsdrive.dashboard.targets import SimulatorTarget, Target
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.sensor_models import SENSOR_MODELS

CHROMIUM = "/usr/bin/chromium"
"""Debian's package `chromium` (`make test` installs it); Playwright's own download cannot work here."""

CHROMIUM_FLAGS = [
    "--no-sandbox",  # CI runs as root
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",  # the machines' closed network refuses Chromium's own connections
    "--disable-component-update",
    "--disable-sync",
]


@contextmanager
def chromium() -> Iterator[Browser]:
    if shutil.which(CHROMIUM) is None:
        raise RuntimeError(f"{CHROMIUM} is missing: `make test` installs Debian's chromium package")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        try:
            yield browser
        finally:
            browser.close()


def simulator(speed: float) -> SimulatorTarget:
    return SimulatorTarget(speed, ExperimentConfig(), SENSOR_MODELS["thesis"])


@contextmanager
def served(target: Target, out: Path, token: str = "test-token") -> Iterator[Server]:
    with Server(Dashboard(target, out, token), port=0) as server:
        yield server


def open_page(browser: Browser, server: Server) -> Page:
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(server.url)
    page.wait_for_function("document.getElementById('status').textContent === 'ready'")
    return page


def choose(page: Page, method: str, floor: str, seed: int, path: str | None = None) -> None:
    page.select_option("#method", method)
    page.select_option("#floor", floor)
    if path is not None:
        page.select_option("#path", path)
    page.fill("#seed", str(seed))
