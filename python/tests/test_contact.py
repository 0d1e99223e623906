"""kneesim.contact against contact.rrd's export."""

import numpy as np
import pytest

import kneesim
from conftest import assert_matches_export


def test_all_models_equal_the_export_bit_for_bit(record):
    res = kneesim.contact(model=None)
    export = record()["contact"]
    assert_matches_export(res, export)
    # Every series the recording has is returned; a series with no value at all (Model 2's
    # v_roll/v_slide: it never slides) is not in the recording.
    logged = {k for k, v in res.items() if k not in ("time", "theta") and not np.isnan(v).all()}
    assert logged == set(export)


def test_one_model(record):
    res = kneesim.contact(kneesim.Params({"contact.step_deg": 1.0}), model=2)
    assert "series/model2/contact_x" in res and "series/model3/contact_x" not in res
    assert "series/model3/s_roll_eq7" not in res and "series/r/derived" in res
    export = record("--set", "contact.step_deg=1.0")["contact"]
    keys = [k for k in res if k not in ("time", "theta")]
    assert_matches_export(res, {k: v for k, v in export.items() if k in keys}, keys)


def test_model3_default_and_units():
    res = kneesim.contact()
    for name in ("contact_x", "s_roll", "s_slide", "v_roll", "v_slide", "rho_a"):
        assert f"series/model3/{name}" in res
    assert res.units["series/model3/v_slide"] == "mm/s"
    assert res.units["series/r/derived"] == "mm"
    assert res.units["theta"] == "deg"
    assert res["theta"][0] == pytest.approx(-5.0) and res["theta"][-1] == pytest.approx(120.0)
    omega = kneesim.Params().get("contact.omega_rad_s")
    np.testing.assert_allclose(res["time"], np.radians(res["theta"] + 5.0) / omega, atol=1e-12)


@pytest.mark.parametrize("model", [0, 4])
def test_model_number_is_checked(model):
    with pytest.raises(ValueError, match="model is 1, 2 or 3"):
        kneesim.contact(model=model)
