"""The garbage collector is paused while quadsym imports and loads its kernels, and only then."""

import gc
import subprocess
import sys

import pytest

from quadsym._startup import collector_paused
from quadsym.dynamics.engine import public_entry


@pytest.fixture
def collector_on():
    was = gc.isenabled()
    gc.enable()
    yield
    gc.enable() if was else gc.disable()


def test_paused_inside_and_restored_after(collector_on):
    with collector_paused():
        assert not gc.isenabled()
    assert gc.isenabled()


def test_restored_after_an_error(collector_on):
    with pytest.raises(RuntimeError), collector_paused():
        raise RuntimeError
    assert gc.isenabled()


def test_left_off_when_it_was_off(collector_on):
    gc.disable()
    with collector_paused():
        with collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()
    assert not gc.isenabled()


def test_objects_made_inside_go_to_the_oldest_generation(collector_on):
    with collector_paused():
        made = [[] for _ in range(3)]
    oldest = {id(obj) for obj in gc.get_objects(generation=2)}
    assert all(id(obj) in oldest for obj in made)
    assert gc.get_freeze_count() == 0


def test_objects_the_process_froze_stay_frozen(collector_on):
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with collector_paused():
            pass
        assert gc.get_freeze_count() == frozen > 0
    finally:
        gc.unfreeze()


def test_an_entry_point_pauses_until_its_first_call_returns(collector_on):
    seen = []

    @public_entry
    def entry(fail=False):
        seen.append(gc.isenabled())
        if fail:
            raise ValueError("bad input")
        return len(seen)

    with pytest.raises(ValueError):
        entry(fail=True)  # raised before its kernels ran: the next call still pauses
    assert gc.isenabled()
    assert entry() == 2
    assert entry() == 3
    assert seen == [False, False, True]
    assert gc.isenabled()


def test_import_leaves_the_collector_on():
    done = subprocess.run(
        [sys.executable, "-c", "import gc, quadsym; print(gc.isenabled(), gc.get_threshold()[0] > 0)"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.split() == ["True", "True"]
