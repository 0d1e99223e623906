"""The code in python/README.md runs, and its Rerun logging gives the recordings' values."""

import importlib.util
import os
import re

import pytest

from conftest import REPO

README = REPO / "python" / "README.md"


def blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_tour_runs(monkeypatch):
    tour = blocks()[0]
    monkeypatch.chdir(REPO)  # it reads data/opensim/subject01_walk1_ik.mot
    scope = {}
    exec(compile(tour, str(README), "exec"), scope)
    assert scope["res"]["forces/f_r/bjk/exo"].shape == scope["res"]["time"].shape
    assert "bjk_peak_abs_f_r_exo" in scope["t"] and "trajectory/psi" in scope["w"]


def test_logging_with_rerun_gives_the_recordings_scalars(record, tmp_path, monkeypatch):
    pytest.importorskip("rerun", reason="rerun-sdk==0.36.3 (.ci/python installs it)")
    spec = importlib.util.spec_from_file_location("check_readback", REPO / "scripts" / "check_readback.py")
    check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check)
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks()[1], str(README), "exec"), {})
    stored = check.read(str(tmp_path / "flexion.rrd"))  # also checks that nothing is NaN
    expected = {
        (entity, "time", round(t * 1e9)): v
        for entity, (times, values) in record()["flexion"].items()
        for t, v in zip(times.tolist(), values.tolist())
    }
    assert stored == expected


def test_the_main_readmes_python_example_runs(monkeypatch):
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n") :]
    code = re.findall(r"```python\n(.*?)```", section, flags=re.S)[0]
    monkeypatch.chdir(REPO)  # it reads data/opensim/
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["res"]["forces/f_r/bjk/exo"].shape == scope["res"]["time"].shape
    assert "bjk_peak_abs_f_r_exo" in scope["t"] and "motion/stance" in scope["w"]
    assert scope["o"]["best"]["violation"] is None
    assert scope["o"]["params"].get("exo.anchor_y_m") == scope["o"]["best"]["design"]["exo.anchor_y_m"]
