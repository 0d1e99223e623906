"""kneesim.motion on a real walking trial (OpenSim's gait2354 example data, subject 01, walk 1;
data/opensim/README.md)."""

import numpy as np
import pytest

import kneesim
from conftest import WALK, WALK_GRF, assert_matches_export


def paper_keys():
    return [k for k in kneesim.flexion(kneesim.Params({"dt": 0.1})) if k != "time"]


def test_walk_equals_the_cli_recording(record):
    res = kneesim.motion(WALK)
    export = record("--set", f"motion.file={WALK}")["flexion"]
    assert_matches_export(res, export, paper_keys())
    t = res["time"]
    assert t[0] == pytest.approx(0.4) and t[-1] == pytest.approx(1.6, abs=1e-3)
    assert res.units["trajectory/psi"] == "deg"
    # gait2354 counts flexion negative: "auto" flips it, so the knee flexes positive.
    assert np.nanmax(res["trajectory/theta"]) > 50.0


def test_options_are_the_motion_keys(record):
    options = dict(from_s=0.5, to_s=1.2, cutoff_hz=8.0, filter_order=2, knee_sign=-1,
                   thigh_columns=["hip_flexion_r"])
    res = kneesim.motion(WALK, kneesim.Params({"eta": 1.0}), **options)
    export = record(
        "--eta", "1.0", "--set", f"motion.file={WALK}", "--set", "motion.from_s=0.5",
        "--set", "motion.to_s=1.2", "--set", "motion.cutoff_hz=8.0",
        "--set", "motion.filter_order=2", "--set", "motion.knee_sign=-1",
        "--set", "motion.thigh_columns=hip_flexion_r",
    )["flexion"]
    assert_matches_export(res, export, paper_keys())
    assert res["time"][0] == pytest.approx(0.5)


def test_stance_from_ground_reactions():
    res = kneesim.motion(WALK, grf_file=WALK_GRF, stance_threshold_n=20.0)
    stance = res["motion/stance"]
    assert set(np.unique(stance)) == {0.0, 1.0}
    t = res["time"]
    # The right foot is in swing until about 0.62 s and again from about 1.41 s.
    assert stance[t < 0.6].max() == 0.0 and stance[(t > 0.7) & (t < 1.35)].min() == 1.0
    swing = stance == 0.0
    for key in ("forces/f_r/bjk/exo", "forces/f_theta/pj/exo", "forces/tau_a/bjk/no_exo",
                "trajectory/theta", "trajectory/psi", "contact/v_slide"):
        assert np.all(np.isfinite(res[key][swing])), key


def test_without_a_motion_file_there_is_no_thigh_series():
    assert "trajectory/psi" not in kneesim.flexion(kneesim.Params({"dt": 0.1}))
