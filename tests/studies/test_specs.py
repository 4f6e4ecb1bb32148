"""Tests of regensus.studies.specs: the road, drive and Monte Carlo specifications.

They are plain data for sweeps and distributed runs: equal by value, picklable, and they
survive a trip through JSON; a bad field is refused when the spec is made, in one line that
names the field.
"""

from __future__ import annotations

import json
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

from regensus.errors import DataFileError, InputError, RegensusError
from regensus.excitation.cycles import DrivingCycle, load_cycle
from regensus.excitation.iso8608 import RoadSpectrum, class_power_factor, road_class_letter
from regensus.studies.specs import DEFAULT_DURATION_S, DriveSpec, MonteCarloSpec, RoadSpec

STOP_GO = DrivingCycle("stop-go", [5.0, 8.0, 12.0, 20.0, 24.0], [0.0, 0.0, 8.0, 12.0, 0.0], "test")


def json_trip(spec):
    """``spec`` written as JSON text and read back."""
    return type(spec).from_dict(json.loads(json.dumps(spec.to_dict())))


@pytest.fixture
def csv_cycle(tmp_path):
    path = tmp_path / "mine.csv"
    path.write_text("time_s,speed_km_per_h\n0,0\n10,36\n20,0\n", encoding="utf-8")
    return path


SPECS = [
    RoadSpec(),
    RoadSpec("e", n_min_cycles_per_m=0.02, n_max_cycles_per_m=2.5, waviness=2.2, tracks=2,
             spacing_m=0.04),
    DriveSpec(speed_m_per_s=20.0),
    DriveSpec(speed_m_per_s=12.5, duration_s=30.0, step_s=5e-4, transient_tolerance=1e-5),
    DriveSpec(cycle="ftp75"),
    DriveSpec(cycle="NEDC", step_s=1e-3),
    DriveSpec(cycle=STOP_GO),
    MonteCarloSpec(),
    MonteCarloSpec(realizations=7, seed=0, confidence=0.9, workers=3),
]


@pytest.mark.parametrize("spec", SPECS, ids=repr)
def test_json_and_pickle_round_trips_give_the_same_spec(spec):
    data = spec.to_dict()
    assert json.loads(json.dumps(data)) == data  # JSON-able: nothing but dicts, lists, numbers, text
    assert json_trip(spec) == spec
    again = pickle.loads(pickle.dumps(spec))
    assert again == spec and type(again) is type(spec)


def test_csv_cycle_round_trips_as_its_path(csv_cycle):
    spec = DriveSpec(cycle=csv_cycle)
    assert spec.cycle == str(csv_cycle)
    assert json_trip(spec) == spec and pickle.loads(pickle.dumps(spec)) == spec
    assert spec.driving_cycle() == load_cycle(csv_cycle)
    assert spec.driving_cycle().max_speed_m_per_s == pytest.approx(10.0, rel=1e-15)


def test_a_cycle_object_travels_with_its_samples():
    data = DriveSpec(cycle=STOP_GO).to_dict()
    assert data["cycle"] == {"name": "stop-go", "time_s": [5.0, 8.0, 12.0, 20.0, 24.0],
                             "speed_m_per_s": [0.0, 0.0, 8.0, 12.0, 0.0], "source": "test"}
    back = json_trip(DriveSpec(cycle=STOP_GO)).cycle
    assert back == STOP_GO and back.distance_m == STOP_GO.distance_m
    # Unpickled, a cycle is as immutable as the original.
    copy = pickle.loads(pickle.dumps(STOP_GO))
    with pytest.raises(ValueError):
        copy.speed_m_per_s[0] = 1.0


def test_specs_are_frozen_and_hashable_values():
    road = RoadSpec("c")
    with pytest.raises(AttributeError):
        road.tracks = 2  # type: ignore[misc]
    assert {RoadSpec("C"), road, RoadSpec("C", tracks=2)} == {RoadSpec("C"), RoadSpec("C", tracks=2)}
    assert hash(DriveSpec(cycle="nedc")) == hash(DriveSpec(cycle="NEDC"))
    assert hash(MonteCarloSpec(5)) == hash(MonteCarloSpec(realizations=5))
    with_samples = DriveSpec(cycle=STOP_GO)
    assert hash(json_trip(with_samples)) == hash(with_samples)
    signed_zero = DrivingCycle("z", [0.0, 1.0], [-0.0, 1.0])
    assert signed_zero == DrivingCycle("z", [0.0, 1.0], [0.0, 1.0])
    assert hash(signed_zero) == hash(DrivingCycle("z", [0.0, 1.0], [0.0, 1.0]))


def test_values_are_normalised():
    assert RoadSpec(" c ").road_class == "C"
    assert RoadSpec(tracks=np.int64(2)).tracks == 2 and type(RoadSpec(tracks=np.int64(2)).tracks) is int
    assert DriveSpec(cycle="Ftp_75").cycle == "FTP-75"
    assert DriveSpec(speed_m_per_s=20).speed_m_per_s == 20.0
    assert DriveSpec(speed_m_per_s=3.0).duration_s == DEFAULT_DURATION_S
    assert MonteCarloSpec(np.int64(4)).realizations == 4
    assert DriveSpec(cycle="HWFET").is_cycle and not DriveSpec(speed_m_per_s=1.0).is_cycle


def test_the_road_spectrum_is_the_class_value_on_the_band():
    road = RoadSpec("D", n_min_cycles_per_m=0.05, n_max_cycles_per_m=1.5, waviness=1.9)
    assert road.spectrum() == RoadSpectrum(1024e-6, 0.1, 1.9, 0.05, 1.5)
    # The default band is ISO 8608's, as in RoadSpectrum.
    assert RoadSpec("C").spectrum() == RoadSpectrum.from_class("C")
    assert RoadSpec("C").same_but_class(RoadSpec("E"))
    assert not RoadSpec("C").same_but_class(RoadSpec("E", tracks=2))
    assert RoadSpec("C", tracks=2).with_class("a") == RoadSpec("A", tracks=2)


def test_one_reader_of_the_class_letter():
    """The spec, the spectrum and the class factor read a letter the same way."""
    for text in ("a", " B", "c ", "D", "e", "F", "g", "H"):
        letter = road_class_letter(text)
        assert RoadSpec(text).road_class == letter == text.strip().upper()
        assert RoadSpectrum.from_class(text) == RoadSpectrum.from_class(letter)
        assert class_power_factor(text, reference=letter) == 1.0
    for bad in ("Z", "AB", "", 3, None):
        with pytest.raises(RegensusError, match="A, B, C, D, E, F, G, H"):
            road_class_letter(bad)
        with pytest.raises(InputError, match=r"^road_class = .*: must be one of A, B, C"):
            RoadSpec(bad)


@pytest.mark.parametrize("make, field", [
    (lambda: RoadSpec("Z"), "road_class"),
    (lambda: RoadSpec(n_min_cycles_per_m=0.0), "n_min_cycles_per_m"),
    (lambda: RoadSpec(n_min_cycles_per_m=3.0), "n_min_cycles_per_m"),
    (lambda: RoadSpec(n_max_cycles_per_m=math.inf), "n_max_cycles_per_m"),
    (lambda: RoadSpec(waviness=-2.0), "waviness"),
    (lambda: RoadSpec(tracks=3), "tracks"),
    (lambda: RoadSpec(tracks=1.0), "tracks"),
    (lambda: RoadSpec(coherence="measured"), "coherence"),
    (lambda: RoadSpec(spacing_m=0.0), "spacing_m"),
    (lambda: RoadSpec(spacing_m=0.2), "spacing_m"),
    (lambda: DriveSpec(), "cycle"),
    (lambda: DriveSpec(speed_m_per_s=10.0, cycle="NEDC"), "cycle"),
    (lambda: DriveSpec(speed_m_per_s=-1.0), "speed_m_per_s"),
    (lambda: DriveSpec(speed_m_per_s=math.nan), "speed_m_per_s"),
    (lambda: DriveSpec(speed_m_per_s="fast"), "speed_m_per_s"),
    (lambda: DriveSpec(speed_m_per_s=10.0, duration_s=0.0), "duration_s"),
    (lambda: DriveSpec(cycle="NEDC", duration_s=100.0), "duration_s"),
    (lambda: DriveSpec(cycle="WLTC"), "cycle"),
    (lambda: DriveSpec(cycle=DrivingCycle("parked", [0.0, 9.0], [0.0, 0.0])), "cycle"),
    (lambda: DriveSpec(cycle="NEDC", step_s=-1e-3), "step_s"),
    (lambda: DriveSpec(speed_m_per_s=10.0, transient_tolerance=1.0), "transient_tolerance"),
    (lambda: MonteCarloSpec(realizations=1), "realizations"),
    (lambda: MonteCarloSpec(realizations=2.0), "realizations"),
    (lambda: MonteCarloSpec(seed=-1), "seed"),
    (lambda: MonteCarloSpec(seed=True), "seed"),
    (lambda: MonteCarloSpec(confidence=1.0), "confidence"),
    (lambda: MonteCarloSpec(confidence="0.9"), "confidence"),
    (lambda: MonteCarloSpec(workers=0), "workers"),
    (lambda: RoadSpec.from_dict({"road_class": "C", "band": 1}), "RoadSpec field"),
    (lambda: MonteCarloSpec.from_dict([("seed", 1)]), "MonteCarloSpec data"),
])
def test_a_bad_field_is_one_line_naming_it(make, field):
    with pytest.raises(InputError) as info:
        make()
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{field} = "), message
    assert ": must " in message or ": give " in message, message


def test_a_missing_cycle_file_is_a_data_file_error(tmp_path):
    with pytest.raises(DataFileError, match=r"^cycle file = .*absent\.csv.: must exist"):
        DriveSpec(cycle=tmp_path / "absent.csv")


def test_from_dict_takes_defaults_for_missing_fields():
    assert RoadSpec.from_dict({}) == RoadSpec()
    assert RoadSpec.from_dict({"tracks": 2}) == RoadSpec(tracks=2)
    assert DriveSpec.from_dict({"cycle": "UDDS"}) == DriveSpec(cycle="UDDS")
    assert MonteCarloSpec.from_dict({"realizations": 3}) == MonteCarloSpec(3)


# --------------------------------------------------------------------------------------------
# A cycle is read once; nothing is read at import
# --------------------------------------------------------------------------------------------


def test_importing_the_cycle_study_reads_no_cycle_data():
    # PAPER_DRIVES names built-in cycles: they are loaded when first driven, not at import.
    # An audit hook sees every file opened while the package is imported.
    code = (
        "import sys\n"
        "opened = []\n"
        "sys.addaudithook(lambda event, args: opened.append(str(args[0])) "
        "if event == 'open' else None)\n"
        "import regensus.studies.cycle\n"
        "bad = [p for p in opened if p.lower().endswith('.csv')]\n"
        "print(repr(bad))\n"
        "regensus.studies.cycle.PAPER_DRIVES[1].driving_cycle()\n"
        "print(any(p.lower().endswith('hwfet.csv') for p in opened))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    # Nothing read at import; driving HWFET then reads its packaged CSV (the hook works).
    assert out == ["[]", "True"]


def test_a_csv_cycle_is_read_once_from_spec_to_study(csv_cycle, monkeypatch):
    from regensus.excitation import cycles
    from regensus.studies.cycle import cycle_study

    reads = []
    original = cycles.DrivingCycle.from_csv.__func__

    def counting(cls, path, *args, **kwargs):
        reads.append(path)
        return original(cls, path, *args, **kwargs)

    monkeypatch.setattr(cycles.DrivingCycle, "from_csv", classmethod(counting))
    drive = DriveSpec(cycle=str(csv_cycle), step_s=2e-3)
    study = cycle_study(RoadSpec("C"), drive, MonteCarloSpec(realizations=2, seed=1, workers=1),
                        models="quarter")
    assert len(reads) == 1
    # The study drove the cycle it read: up to 10 m/s in 10 s and back to rest, 100 m.
    assert study.cycles["mine"].distance_m == pytest.approx(100.0)
    assert study[("C", "mine", "quarter")].mean_total_power_w > 0


def test_drive_rules_start_with_must():
    with pytest.raises(InputError, match=r"^cycle = None: must be given when speed_m_per_s"):
        DriveSpec()
    with pytest.raises(InputError, match=r"^cycle = 'NEDC': must be None when speed_m_per_s"):
        DriveSpec(speed_m_per_s=10.0, cycle="NEDC")
    still = DrivingCycle("still", [0.0, 10.0], [0.0, 0.0])
    with pytest.raises(InputError, match=r"^cycle = 'still': must move some time"):
        DriveSpec(cycle=still)
