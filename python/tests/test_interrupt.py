"""Ctrl-C during a run raises KeyboardInterrupt (the binding checks between chunks)."""

import _thread
import threading
import time

import pytest

import kneesim


def test_ctrl_c_stops_a_long_run():
    # 2 s at dt = 2 µs: a million samples, far longer than the 0.2 s before the interrupt.
    p = kneesim.Params({"dt": 2e-6})
    timer = threading.Timer(0.2, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            kneesim.flexion(p)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 30.0
