"""Tests of the sine-road speed study (:mod:`regensus.studies.sine`) and ``regensus sine``.

The time method (exact FOH simulation from rest, averaged after the transient) and the
frequency method (steady-state harmonic response) must agree; the frequency method must be
the harmonic response at f = v / wavelength with the rear wheels lagging by the phase
2 pi wheelbase / wavelength; the full model on a road with left = right is two half models.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from regensus.cli import main
from regensus.errors import InputError
from regensus.solvers.frequency import harmonic_response
from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE, build_model
from regensus.studies.run_length import slowest_decay_rate_1_per_s
from regensus.studies.sine import PAPER_SPEEDS_M_PER_S, sine_speed_study

SPEEDS = (0.0, 1.0, 10.0, 30.0)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def time_study():
    return sine_speed_study(MODEL_NAMES, SPEEDS, method="time")


@pytest.fixture(scope="module")
def freq_study():
    return sine_speed_study(MODEL_NAMES, SPEEDS, method="frequency")


def samples_per_period(speed: float, wavelength: float = 1.0, minimum: int = 200) -> int:
    """The documented rule: step at most 1 ms and at least `minimum` samples per period."""
    period = wavelength / speed
    return max(minimum, math.ceil(period / min(1e-3, period / minimum) - 1e-9))


def test_study_shape_and_metadata(time_study, freq_study):
    for study, method in ((time_study, "time"), (freq_study, "frequency")):
        assert study.method == method
        np.testing.assert_array_equal(study.speeds_m_per_s, SPEEDS)
        assert study.amplitude_m == 0.03 and study.wavelength_m == 1.0
        assert set(study.results) == set(MODEL_NAMES)
        for name in MODEL_NAMES:
            r = study[name]
            model = build_model(name)
            assert r.model_name == name
            assert r.vehicle_scale == VEHICLE_SCALE[name]
            assert r.total_power_w.shape == (len(SPEEDS),)
            assert tuple(r.per_rsa_power_w) == model.corner_names
            np.testing.assert_allclose(r.total_power_w, sum(r.per_rsa_power_w.values()),
                                       rtol=1e-14, atol=0)
            assert study.transient_s[name] == pytest.approx(
                math.log(1e6) / slowest_decay_rate_1_per_s(model), rel=1e-12)
    assert VEHICLE_SCALE == {"quarter": 4, "half": 2, "full": 1}
    assert PAPER_SPEEDS_M_PER_S == (1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)
    assert freq_study.averaging_s is None
    # Time method: whole periods, at least 20 of them and at least 2 s.
    for k, v in enumerate(SPEEDS):
        window = time_study.averaging_s[k]
        assert window >= 2.0 - 1e-9
        if v > 0:
            periods = window * v
            assert periods == pytest.approx(round(periods), abs=1e-6)
            assert round(periods) >= 20


def test_time_and_frequency_methods_agree(time_study, freq_study):
    for name in MODEL_NAMES:
        t, f = time_study[name], freq_study[name]
        for k, v in enumerate(SPEEDS):
            if v == 0:
                continue
            assert f.total_power_w[k] > 0
            assert t.total_power_w[k] == pytest.approx(f.total_power_w[k], rel=5e-3)
            # Sharper: the sampled (piecewise-linear) input scales the power by sinc^4(1/N).
            n = samples_per_period(v)
            expected = f.total_power_w[k] * np.sinc(1.0 / n) ** 4
            assert t.total_power_w[k] == pytest.approx(expected, rel=1e-6)
            for c in t.per_rsa_power_w:
                assert t.per_rsa_power_w[c][k] == pytest.approx(
                    f.per_rsa_power_w[c][k] * np.sinc(1.0 / n) ** 4, rel=1e-6)


def test_zero_speed_gives_zero_power(time_study, freq_study):
    for name in MODEL_NAMES:
        assert freq_study[name].total_power_w[0] == 0.0
        assert all(p[0] == 0.0 for p in freq_study[name].per_rsa_power_w.values())
        # The time method starts at rest on a road whose elevation under the front wheel is
        # not zero (the rear axle starts at the road origin): what is left of that step
        # after the transient is rounding-level.
        assert 0.0 <= time_study[name].total_power_w[0] < 1e-9
        assert time_study[name].total_power_w[0] < 1e-9 * time_study[name].total_power_w[1]


def test_full_model_is_two_half_models(time_study, freq_study):
    moving = np.array(SPEEDS) > 0
    np.testing.assert_allclose(freq_study["full"].total_power_w,
                               2 * freq_study["half"].total_power_w, rtol=1e-9, atol=0)
    # The same step and the same inputs: far inside the time method's accuracy.
    np.testing.assert_allclose(time_study["full"].total_power_w[moving],
                               2 * time_study["half"].total_power_w[moving], rtol=1e-6)
    for study in (time_study, freq_study):
        full, half = study["full"].per_rsa_power_w, study["half"].per_rsa_power_w
        for side in ("L", "R"):
            np.testing.assert_allclose(full["F" + side][moving], half["F"][moving], rtol=1e-6)
            np.testing.assert_allclose(full["R" + side][moving], half["R"][moving], rtol=1e-6)


def test_time_method_energy_account(time_study, freq_study):
    for name in MODEL_NAMES:
        imbalance = time_study[name].energy_relative_imbalance
        assert imbalance.shape == (len(SPEEDS),)
        assert np.all(imbalance < 1e-6)
        assert freq_study[name].energy_relative_imbalance is None


@pytest.mark.parametrize("wavelength", [1.0, 1.28, 0.8, 2.5])
def test_frequency_method_is_the_delayed_harmonic_response(wavelength):
    amplitude = 0.02
    speeds = (1.0, 4.0, 9.0, 17.0)
    study = sine_speed_study(MODEL_NAMES, speeds, amplitude, wavelength, method="frequency")
    wheelbase = 3.2
    lag = np.exp(-2j * np.pi * wheelbase / wavelength)
    for name in MODEL_NAMES:
        model = build_model(name)
        # The rear wheels lag the front by 2 pi wheelbase / wavelength; the common phase of
        # all wheels does not change a mean power.
        y = np.array([amplitude * (lag if c.behind_front_axle_m > 0 else 1.0)
                      for c in model.corners])
        for k, v in enumerate(speeds):
            response = harmonic_response(model, [v / wavelength], y)
            per_rsa = response.mean_harvested_power_w[0]
            assert study[name].total_power_w[k] == pytest.approx(per_rsa.sum(), rel=1e-10)
            for i, c in enumerate(model.corner_names):
                assert study[name].per_rsa_power_w[c][k] == pytest.approx(per_rsa[i], rel=1e-10)
    if wavelength == 1.28:
        # Rear half a wavelength behind: the delay matters (in-phase wheels give another answer).
        model = build_model("half")
        in_phase = harmonic_response(model, [1.0 / wavelength], [amplitude, amplitude])
        assert abs(in_phase.mean_harvested_power_w.sum() / study["half"].total_power_w[0] - 1) > 0.05


def test_frequency_method_scales_with_amplitude_squared():
    a = sine_speed_study(("quarter", "full"), (3.0, 12.0), 0.01, method="frequency")
    b = sine_speed_study(("quarter", "full"), (3.0, 12.0), 0.03, method="frequency")
    for name in ("quarter", "full"):
        np.testing.assert_allclose(b[name].total_power_w, 9 * a[name].total_power_w, rtol=1e-12)


def test_time_method_with_another_wavelength_agrees_with_frequency():
    speeds = (6.0,)
    t = sine_speed_study(("half",), speeds, 0.02, 2.0, method="time")
    f = sine_speed_study(("half",), speeds, 0.02, 2.0, method="frequency")
    n = samples_per_period(6.0, 2.0)
    assert t["half"].total_power_w[0] == pytest.approx(
        f["half"].total_power_w[0] * np.sinc(1.0 / n) ** 4, rel=1e-6)


def test_progress_is_done_and_total_over_the_cases():
    # The same meaning as in the road and cycle studies: progress(done, total), once with 0
    # before the first case, then after each (model, speed) case; the frequency method
    # counts cases.
    calls = []
    sine_speed_study(("quarter", "half"), (5.0, 10.0), method="frequency",
                     progress=lambda done, total: calls.append((done, total)))
    assert calls == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]


def test_time_method_progress_counts_the_samples_of_each_case():
    # Counted in samples, so the ETA follows the work: at 10 m/s on a 1 m road the step is
    # half the 1 ms of 5 m/s, so a case of 10 m/s is the larger step of the count.
    calls = []
    sine_speed_study(("quarter", "half"), (5.0, 10.0), method="time",
                     progress=lambda done, total: calls.append((done, total)))
    total = calls[0][1]
    assert calls[0] == (0, total) and calls[-1] == (total, total) and len(calls) == 5
    assert {t for _, t in calls} == {total}
    steps = np.diff([d for d, _ in calls])
    assert steps[1] > steps[0] and steps[3] > steps[2]


def test_one_model_name_is_one_model():
    # A bare name is the model, not its letters; the same power as the one-element tuple.
    one = sine_speed_study("quarter", (8.0,), method="frequency")
    assert list(one.results) == ["quarter"]
    assert one["quarter"].total_power_w.tolist() == sine_speed_study(
        ("quarter",), (8.0,), method="frequency")["quarter"].total_power_w.tolist()


def test_time_and_frequency_methods_agree_on_one_speed():
    # Two separate code paths compute the same steady-state mean power (the time average
    # over whole periods after the transient).
    time = sine_speed_study("quarter", (7.0,), method="time")["quarter"].total_power_w[0]
    freq = sine_speed_study("quarter", (7.0,), method="frequency")["quarter"].total_power_w[0]
    assert time == pytest.approx(freq, rel=1e-3)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"speeds_m_per_s": (1.0, -2.0)}, r"speeds_m_per_s\[1\] = -2\.0: must lie in \[0, 150\] m/s"),
    ({"speeds_m_per_s": (math.nan,)}, r"speeds_m_per_s\[0\] = nan: must lie in \[0, 150\] m/s"),
    ({"speeds_m_per_s": (1.0, 150.5)}, r"speeds_m_per_s\[1\] = 150\.5: must lie in \[0, 150\] m/s"),
    ({"speeds_m_per_s": ()}, "at least one speed"),
    ({"amplitude_m": 0.0}, "amplitude"),
    ({"wavelength_m": -1.0}, "wavelength"),
    ({"method": "fast"}, "method"),
])
def test_bad_study_input(kwargs, fragment):
    args = {"models": ("quarter",), "speeds_m_per_s": (1.0,), "method": "frequency", **kwargs}
    with pytest.raises(InputError, match=fragment):
        sine_speed_study(**args)


@pytest.mark.parametrize("tolerance", [0.0, 1.5])
def test_bad_transient_tolerance_is_an_input_error(tolerance):
    with pytest.raises(InputError, match="transient_tolerance"):
        sine_speed_study(("quarter",), (5.0,), method="time", transient_tolerance=tolerance)


# --------------------------------------------------------------------------------------------
# The CLI
# --------------------------------------------------------------------------------------------


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_sine_frequency_json(capsys):
    code, out, err = run(capsys, "sine", "--method", "frequency", "--speeds", "1,10,30", "--json")
    assert code == 0, err
    assert err == ""
    data = json.loads(out)
    assert data["speeds_m_per_s"] == [1.0, 10.0, 30.0]
    assert data["method"] == "frequency"
    study = sine_speed_study(MODEL_NAMES, (1.0, 10.0, 30.0), method="frequency")
    for name, scale in (("quarter", 4), ("half", 2), ("full", 1)):
        entry = data[name]
        assert entry["vehicle_scale"] == scale
        assert isinstance(entry["total_power_w"], list) and len(entry["total_power_w"]) == 3
        np.testing.assert_allclose(entry["total_power_w"], study[name].total_power_w, rtol=1e-12)
        assert set(entry["per_rsa_power_w"]) == set(build_model(name).corner_names)
        for c, values in entry["per_rsa_power_w"].items():
            np.testing.assert_allclose(values, study[name].per_rsa_power_w[c], rtol=1e-12)


def test_cli_sine_time_json_for_one_model(capsys):
    code, out, err = run(capsys, "sine", "--model", "quarter", "--speeds", "10", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data) >= {"speeds_m_per_s", "quarter"}
    assert "half" not in data and "full" not in data
    entry = data["quarter"]
    assert entry["energy_relative_imbalance"][0] < 1e-6
    assert entry["transient_s"] > 0 and entry["averaging_s"][0] >= 2.0
    freq = sine_speed_study(("quarter",), (10.0,), method="frequency")
    assert entry["total_power_w"][0] == pytest.approx(freq["quarter"].total_power_w[0], rel=5e-3)


def test_cli_sine_text_and_out(capsys, tmp_path):
    out_dir = tmp_path / "sine"
    code, out, err = run(capsys, "sine", "--method", "frequency", "--speeds", "1,10,30",
                         "--out", str(out_dir))
    assert code == 0, err
    assert "wrote sine_speed.csv and sine_speed.png" in out
    assert "4 x quarter [W]" in out and "2 x half [W]" in out and "1 x full [W]" in out
    png = (out_dir / "sine_speed.png").read_bytes()
    assert png.startswith(PNG_MAGIC)
    with open(out_dir / "sine_speed.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(line for line in handle if not line.startswith("#")))
    header, body = rows[0], rows[1:]
    columns = {h: [float(row[i]) for row in body] for i, h in enumerate(header)}
    assert columns["speed_m_per_s"] == [1.0, 10.0, 30.0]
    study = sine_speed_study(MODEL_NAMES, (1.0, 10.0, 30.0), method="frequency")
    for name in MODEL_NAMES:
        total = study[name].total_power_w
        np.testing.assert_allclose(columns[f"{name}_total_power_w"], total, rtol=1e-6)
        np.testing.assert_allclose(columns[f"{name}_vehicle_scaled_power_w"],
                                   VEHICLE_SCALE[name] * total, rtol=1e-6)


@pytest.mark.parametrize("speeds", ["1,abc", "", "1,,2", "--5", "-5", "nan", "1,inf"])
def test_cli_sine_bad_speeds(capsys, speeds):
    code, out, err = run(capsys, "sine", "--method", "frequency", f"--speeds={speeds}")
    assert code != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("regensus: error:")
    assert "Traceback" not in err


def test_a_step_finer_than_wk_takes_leaves_only_the_figures_out():
    # 21 m/s on a 1 cm road: 2100 Hz at 200 samples per period, a step of 2.4 us, finer than
    # the 2.5 us of the Wk filter. The power is simulated as ever; the figures are left out
    # (the run failed on the filter's step check after the slower speeds had been run).
    t = sine_speed_study("quarter", (21.0,), wavelength_m=0.01, transient_tolerance=0.04)
    f = sine_speed_study("quarter", (21.0,), wavelength_m=0.01, method="frequency")
    assert t["quarter"].merit == (None,)
    assert t["quarter"].total_power_w[0] == pytest.approx(f["quarter"].total_power_w[0],
                                                          rel=1e-3)
