"""The local pool's housekeeping: the collector's garbage collection, the chunks it hands out."""

from __future__ import annotations

import gc

from rlsdrive.run.pool import gc_paused, parallel_map


def _collecting(_: int) -> bool:
    return gc.isenabled()


def test_collection_is_paused_inside_and_restored_after() -> None:
    assert gc.isenabled()
    with gc_paused():
        assert not gc.isenabled()
        with gc_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the inner block leaves the outer one's pause alone
    assert gc.isenabled()
    gc.disable()
    try:
        with gc_paused():
            pass
        assert not gc.isenabled()  # disabled before: left disabled
    finally:
        gc.enable()


def test_the_parent_collects_results_unpaused_by_its_workers_and_in_order() -> None:
    """Workers keep their own collector; the results come back in order, and afterwards the parent's
    collector runs again."""
    assert parallel_map(_collecting, list(range(70)), jobs=2) == [True] * 70
    assert parallel_map(_collecting, [1, 2, 3], jobs=1) == [False] * 3  # in this process: paused
    assert gc.isenabled()
