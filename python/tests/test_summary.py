"""kneesim.summary against `kneesim summary`."""

import re

import pytest

import kneesim


@pytest.mark.parametrize("args,values", [
    ([], {}),
    (["--eta", "1.0", "--dt", "0.0005"], {"eta": 1.0, "dt": 0.0005}),
    (["--set", "r_source=model3", "--set", "exo.knee_offset_x_m=0.01"],
     {"r_source": "model3", "exo.knee_offset_x_m": 0.01}),
])
def test_text_is_what_the_cli_prints(cli, args, values):
    s = kneesim.summary(kneesim.Params(values))
    assert s["text"] == cli("summary", *args).stdout


def test_numbers_are_the_printed_ones():
    s = kneesim.summary()
    text = s["text"]
    assert s["eta_kg_per_m"] == 0.5
    a, b = s["switch_angles_deg"]
    assert f"phase switches at {a:.1f}° and {b:.1f}°" in text
    c = s["contact"]
    assert f"negative beyond θ = {c['model2_negative_from_deg']:.4f}°" in text
    assert f"Model 3's smallest: {c['model3_min_x_mm']:.3f} mm" in text
    lo, hi = c["model3_forward_sliding_deg"]
    assert f"from {lo:.2f}° to {hi:.2f}°" in text
    assert f"at θ = 0: {c['model3_ratio_at_zero']:.3f}" in text
    for case, label in (("bjk", "BJK"), ("pj", "PJ")):
        f = s["flexion"][case]
        line = next(l for l in text.splitlines() if l.startswith(f"{label:<4} largest r"))
        assert f"= {f['r_growth_mm']:7.3f} mm" in line
        printed = re.search(r"condition number = +(\S+) ", line).group(1)  # Rust's 2.3244e2
        assert float(printed) == float(f"{f['max_condition']:.4e}")
        assert f"singular samples = {f['singular_samples']} " in line
        assert f"smallest |bend| = {f['min_abs_bend_deg']:.3f}°" in line
    # The load table, row by row.
    rows = [l for l in text.splitlines() if re.match(r"^-?\d+°", l)]
    assert len(rows) == len(s["loads"])
    for row, r in zip(rows, s["loads"]):
        assert row.startswith(r["label"])
        b = r["bjk"]
        assert f"{b['no_exo']['f_r']:9.3f}" in row
        assert f"{b['exo']['f_r']:9.3f}" in row
    z = s["zero_crossings"][0]
    assert z["eta_kg_per_m"] == 0.5 and z["paper"] == (39.0, -24.0)
    before, after = z["exo"]["bjk"]
    assert f"({before:9.2f}, {after:9.2f})" in text


def test_flexion_quantities_equal_the_sweep_columns():
    s = kneesim.summary()
    row = kneesim.sweep(vary={"eta": [0.5]})
    for case in ("bjk", "pj"):
        for name, v in s["flexion"][case].items():
            col = f"{case}_{name}"
            if col in row:
                expected = float("nan") if v is None else float(v)
                got = float(row[col][0])
                assert got == expected or (got != got and expected != expected), col
