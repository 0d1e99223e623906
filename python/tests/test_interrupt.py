"""Ctrl-C during a run raises KeyboardInterrupt at once (the binding checks between chunks of
the run instead of after it)."""

import _thread
import threading
import time

import pytest

import kneesim


def test_ctrl_c_stops_a_long_run():
    # 2 s at dt = 0.5 µs: four million samples, seconds of work.
    p = kneesim.Params({"dt": 5e-7})
    fired = []

    def ctrl_c():
        fired.append(time.perf_counter())
        _thread.interrupt_main()  # what SIGINT does: Python's handler raises KeyboardInterrupt

    timer = threading.Timer(0.3, ctrl_c)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            kneesim.flexion(p)
        stopped = time.perf_counter()
    finally:
        timer.cancel()
    assert fired, "the interrupt never fired"
    # Within a few chunks of 16 384 samples, not at the end of the run.
    assert stopped - fired[0] < 1.0, (fired[0] - start, stopped - start)
