"""Issue 23, forecast coverage: a flight (departure to arrival at the cruise speed) outside the
forecast's valid times is refused by ``plan``, naming ``forecast.departure``, before anything
is written. The file: 4 hourly steps from 2026-05-01T06:00 (valid until 10:00); the flight
takes 2.5 h."""

from __future__ import annotations

import numpy as np
import pytest
import tomli_w
from tests.cli.test_bad_inputs import files, one_line
from tests.env.test_forecast import START_KM, scene, weather_file

from vastpath.env.forecast import check_coverage, forecast_dataset
from vastpath.errors import InputError

SPEED_KMH = START_KM / 2.5

OUTSIDE = [
    "2030-05-01T06:00",  # years after the last step
    "2001-05-01T06:00",  # years before the first
    "2026-04-30T06:00",
    "2026-05-01T05:59",  # a minute before the first step
    "2026-05-01T00:00",
    "2026-05-01T07:31",  # arrives a minute after the last step's hour
    "2026-05-01T08:00",
    "2026-05-01T09:00",  # leaves in the last step, arrives past it
    "2026-05-01T10:00",
    "2026-05-02T06:00",
    "1970-01-01T00:00",
]
INSIDE = ["2026-05-01T06:00", "2026-05-01T07:00", "2026-05-01T07:29"]


@pytest.mark.parametrize("departure", OUTSIDE)
def test_a_flight_outside_the_forecast_is_refused(run_cli, tmp_path, departure):
    data = scene(weather_file(tmp_path / "vis.nc", ()), SPEED_KMH, departure)
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(data.model_dump(mode="json", exclude_none=True)))
    before = files(tmp_path)
    line = one_line(run_cli("plan", str(path), "--out", str(tmp_path / "out"), "--no-figures"),
                    "forecast.departure", "2026-05-01T06:00:00", "2026-05-01T10:00:00")  # fmt: skip
    assert "not covered" in line
    assert files(tmp_path) == before


@pytest.mark.parametrize("departure", INSIDE)
def test_a_flight_inside_the_forecast_is_read(tmp_path, departure):
    ds = forecast_dataset(scene(weather_file(tmp_path / "vis.nc", ()), SPEED_KMH, departure))
    assert ds.attrs["forecast"]


@pytest.mark.parametrize(
    ("departure", "flight_h", "covered"),
    [("06:00", 4.0, True), ("06:00", 4.01, False), ("05:59", 0.0, False), ("10:00", 0.0, True),
     ("09:59", 0.02, False), ("08:00", 2.0, True)],
)  # fmt: skip
def test_coverage_by_hand(departure, flight_h, covered):
    """Steps at 06, 07, 08 and 09 h: valid from 06:00 until 10:00."""
    valid = np.datetime64("2026-05-01T06:00", "s") + np.arange(4) * np.timedelta64(1, "h")
    dep = np.datetime64(f"2026-05-01T{departure}", "s")
    if covered:
        check_coverage(valid, dep, flight_h * 3600.0)
    else:
        with pytest.raises(InputError, match=r"forecast\.departure"):
            check_coverage(valid, dep, flight_h * 3600.0)
