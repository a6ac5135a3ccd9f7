"""The manual's input advice as options (SPEC 8): --smooth-length and
--activation-exponent, one implementation (vm_core.preprocess) for the API
and the command line, tested on the manual's reasons for them."""
import csv

import numpy as np
import pytest

import vm_core
from vm_core import shipped
from vm_core.cli import main
from vm_core.errors import ValidationError
from vm_core.muscles import Muscle
from vm_core.preprocess import activation_power, smooth_length


@pytest.fixture(scope="module")
def mdb():
    return vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))


def test_smoothing_shrinks_the_velocity_spikes_of_a_quantised_length_trace(mdb):
    """A length recorded at 0.5 mm resolution steps; linear interpolation turns
    each step into a burst of velocity (and of force).  Smoothing removes them."""
    m = vm_core.build_model(mdb, "Brachialis", recruitment="natural-continuous")
    t = np.arange(0, 1.0, 1e-3)
    true = 0.145 + 0.01 * np.sin(2 * np.pi * t)
    quantised = np.round(true / 5e-4) * 5e-4
    u = np.full_like(t, 0.5)
    ref = m.simulate(t, true, u)
    raw = m.simulate(t, quantised, u)
    smooth = m.simulate(t, smooth_length(t, quantised, 10.0), u)
    late = t > 0.1

    def spikes(r):
        return (np.max(np.abs(r.fascicle_velocity - ref.fascicle_velocity)[late]),
                np.max(np.abs(r.force - ref.force)[late]))
    (v_raw, f_raw), (v_s, f_s) = spikes(raw), spikes(smooth)
    assert v_s < 0.3 * v_raw and f_s < 0.5 * f_raw


def test_smoothing_is_zero_phase():
    t = np.arange(0, 2.0, 1e-3)
    x = np.sin(2 * np.pi * 1.0 * t)
    y = smooth_length(t, x, 20.0)
    mid = slice(200, -200)
    assert np.max(np.abs(y - x)[mid]) < 1e-3          # a 1 Hz sine passes a 20 Hz low-pass undelayed


def test_square_root_activation_makes_the_mean_frequency_envelope_closer_to_linear(mdb):
    """Manual, Appendix C: with few units the mean firing frequency rises
    faster than linearly with activation; u^(1/2) straightens it."""
    db = mdb.copy() if hasattr(mdb, "copy") else vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    db.add_muscle(Muscle("Five", 100, 10, 10, 22, 0.8))
    db.set_fraction_units(db.index("Five"), "S", 1.0, 5)
    spec = vm_core.build_model(db, "Five", recruitment="natural-discrete").spec
    assert spec.n_units == 5
    thr = np.array(spec.unit_threshold)
    ft = spec.types[0]

    def mean_envelope(U):                       # SPEC 3, averaged over the 5 units
        U = np.asarray(U)[:, None]
        f = ft["fmin"] + (ft["fmax"] - ft["fmin"]) * (U - thr) / (1 - thr)
        return np.where(U >= thr, f, 0.0).mean(axis=1)

    u = np.linspace(0, 1, 201)

    def distance_from_linear(e):
        return np.max(np.abs(e - (e[0] + (e[-1] - e[0]) * u)))
    plain = distance_from_linear(mean_envelope(u))
    rooted = distance_from_linear(mean_envelope(activation_power(u, 0.5)))
    assert rooted < 0.5 * plain


@pytest.mark.parametrize("x", [0.0, -0.5, 1.5, float("nan")])
def test_exponent_range(x):
    with pytest.raises(ValidationError, match="activation exponent"):
        activation_power([0.5], x)


def test_smoothing_refusals():
    t = np.arange(0, 0.1, 1e-3)
    with pytest.raises(ValidationError, match="half the row rate"):
        smooth_length(t, np.ones_like(t), 500.0)
    uneven = t.copy()
    uneven[5] += 3e-4
    with pytest.raises(ValidationError, match="evenly spaced"):
        smooth_length(uneven, np.ones_like(t), 10.0)
    with pytest.raises(ValidationError, match="rows"):
        smooth_length(t[:5], np.ones(5), 10.0)


def _write_csv(p, t, L, u):
    with open(p, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "length", "activation"])
        w.writerows(zip(t, L, u))


def _read_force(p):
    with open(p, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["force"]) for r in rows])


def test_cli_options_use_the_same_functions(mdb, tmp_path, capsys):
    t = np.arange(0, 0.3, 1e-3)
    L = np.round((0.145 + 0.005 * np.sin(2 * np.pi * 2 * t)) / 5e-4) * 5e-4
    u = np.clip(t / 0.2, 0, 1)
    _write_csv(tmp_path / "in.csv", t, L, u)
    db = shipped.path(shipped.SAMPLE_MUSCLES)
    assert main(["simulate", db, "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                 "--output", str(tmp_path / "out.csv"), "--smooth-length", "15",
                 "--activation-exponent", "0.5"]) == 0
    model = vm_core.build_model(mdb, "Brachialis")
    want = model.simulate(t, smooth_length(t, L, 15.0), activation_power(u, 0.5)).force
    assert np.allclose(_read_force(tmp_path / "out.csv"), want, rtol=0, atol=1e-9)
    capsys.readouterr()
    assert main(["simulate", db, "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                 "--output", str(tmp_path / "o2.csv"), "--smooth-length", "600"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "half the row rate" in err and "in.csv" in err
    assert main(["simulate", db, "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                 "--output", str(tmp_path / "o2.csv"), "--activation-exponent", "2"]) == 1
    assert "0 < X <= 1" in capsys.readouterr().err


def test_long_runs_show_progress_and_give_the_same_result(mdb, tmp_path, capsys):
    from vm_core import cli_sim
    model = vm_core.build_model(mdb, "Brachialis", recruitment="natural-continuous")
    t = np.arange(0, 0.5, 1e-3)
    L = 0.145 + 0.005 * np.sin(2 * np.pi * 3 * t)
    u = np.clip(t / 0.2, 0, 1)
    whole = model.simulate(t, L, u)
    seen = []
    pieces = cli_sim.simulate_with_progress(model, t, L, u, None, seen.append, chunks=7)
    assert seen[-1] == 1.0 and len(seen) == 7 and seen == sorted(seen)
    assert np.allclose(pieces.force, whole.force, rtol=0, atol=1e-9 * whole.force.max())
    assert len(pieces.time) == len(t)
    # the command line switches progress on when the estimate passes 2 s
    long_t = np.arange(0, 3000.0, 1.0)
    assert cli_sim.expected_seconds(model, long_t) > cli_sim.PROGRESS_AFTER_S
    assert cli_sim.expected_seconds(model, t) < cli_sim.PROGRESS_AFTER_S


def test_cli_shows_progress_on_stderr_for_a_long_run(tmp_path, capsys, monkeypatch):
    from vm_core import cli_sim
    monkeypatch.setattr(cli_sim, "PROGRESS_AFTER_S", 0.0)     # every run counts as long here
    t = np.arange(0, 0.2, 1e-3)
    _write_csv(tmp_path / "in.csv", t, np.full_like(t, 0.145), np.clip(t / 0.1, 0, 1))
    assert main(["simulate", shipped.path(shipped.SAMPLE_MUSCLES), "--muscle", "Brachialis", "--input",
                 str(tmp_path / "in.csv"), "--output", str(tmp_path / "out.csv")]) == 0
    err = capsys.readouterr().err
    assert "simulating Brachialis" in err and "100%" in err
    assert len(_read_force(tmp_path / "out.csv")) == len(t)
