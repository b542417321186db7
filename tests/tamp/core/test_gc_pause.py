"""pause_gc: the cyclic collector is paused inside, restored once by the outermost pause."""

from __future__ import annotations

import gc

from tamp.core.gc_pause import pause_gc


def test_nested_pauses_restore_the_collector_once():
    """Inside (nested) pauses the collector is off; after the outermost it is on again."""
    was = gc.isenabled()
    gc.enable()
    try:
        with pause_gc():
            assert not gc.isenabled()
            with pause_gc():
                assert not gc.isenabled()
            assert not gc.isenabled()

        assert gc.isenabled()
    finally:
        if not was:
            gc.disable()


def test_a_disabled_collector_stays_disabled():
    """A pause does not switch on a collector that was off."""
    was = gc.isenabled()
    gc.disable()
    try:
        with pause_gc():
            pass

        assert not gc.isenabled()
    finally:
        if was:
            gc.enable()
