"""Test responses (protocols): what a physiologist expects to see."""
import numpy as np
import pytest

import vm_core
from vm_core import protocols as P
from vm_core import shipped


@pytest.fixture(scope="module")
def models():
    mdb = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    return {s: vm_core.build_model(mdb, "Brachialis", recruitment=s)
            for s in ("natural-discrete", "natural-continuous", "intramuscular-fes", "natural-discrete-bc")}


def test_optimal_length_puts_fascicle_at_L0(models):
    m = models["natural-discrete"]
    r = P.twitch(m, duration=0.04)  # before the pulse: passive
    assert r.fascicle_length[0] == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("strategy", ["natural-discrete", "natural-continuous", "intramuscular-fes",
                                      "natural-discrete-bc"])
def test_twitch_is_smaller_than_tetanus_and_relaxes(models, strategy):
    m = models[strategy]
    tw, te = P.twitch(m), P.tetanus(m, activation=1.0, frequency=60)
    assert 0 < tw.peak_force() < 0.8 * te.peak_force()
    assert tw.force[-1] < 0.2 * tw.peak_force() + tw.force[0]
    plateau = te.force_f0[(te.time > 0.45) & (te.time < 0.6)]
    assert 0.7 < plateau.mean() < 1.1  # near F0 at L0 and full activation


def test_activation_ramp_force_rises_monotonically_while_ramping(models):
    r = P.activation_ramp(models["natural-continuous"])
    seg = r.force[(r.time > 0.2) & (r.time < 1.1)]
    assert np.all(np.diff(seg) > -1e-6 * r.peak_force())


def test_sine_activation_follows_the_period(models):
    r = P.sine_activation(models["natural-continuous"], hz=2.0)
    late = r.time > 1.0
    f = r.force[late]
    t = r.time[late]
    peaks = t[1:-1][(f[1:-1] > f[:-2]) & (f[1:-1] >= f[2:])]
    assert np.diff(peaks).mean() == pytest.approx(0.5, abs=0.02)


def test_stretch_exceeds_and_shortening_falls_below_isometric(models):
    m = models["natural-discrete"]
    iso = P.tetanus(m, activation=1.0, on=0.0, off=2.0, duration=0.8).force_f0[-1]
    st = P.stretch(m, velocity=1.0)
    sh = P.shortening(m, velocity=1.0)
    at_L0 = lambda r: r.force_f0[np.argmin(np.abs(r.fascicle_length - 1) + (r.time < 0.45) * 10)]
    assert at_L0(st) > 1.1 * iso
    assert at_L0(sh) < 0.8 * iso
    assert st.fascicle_velocity[(st.time > 0.5) & (st.time < 0.6)].mean() == pytest.approx(1.0, rel=0.15)


def test_force_length_sweep_peaks_near_L0(models):
    r = P.force_length(models["natural-discrete"], lengths=np.linspace(0.7, 1.5, 9))
    active = r.y - r.passive
    assert r.x[np.argmax(active)] == pytest.approx(1.0, abs=0.15)
    assert r.passive[-1] > r.passive[0] and r.passive[0] == pytest.approx(0, abs=1e-3)
    assert r.x_label == "fascicle length (L0)"


def test_force_velocity_sweep_shape(models):
    r = P.force_velocity(models["natural-continuous"], velocities=[-2, -0.5, 0.5, 1])
    assert np.all(np.diff(r.x) > 0)
    assert np.all(np.diff(r.y) > 0)  # force rises from shortening to lengthening
    assert r.y[0] < 0.6 and r.y[-1] > 1.0


def test_run_dispatch_and_unknown_protocol(models):
    assert P.run(models["natural-discrete"], "twitch").protocol == "twitch"
    with pytest.raises(ValueError, match="unknown protocol"):
        P.run(models["natural-discrete"], "jump")


def test_sweeps_report_progress(models):
    seen = []
    P.force_length(models["natural-continuous"], lengths=[0.9, 1.0, 1.1], progress=seen.append)
    assert seen == pytest.approx([1 / 3, 2 / 3, 1.0])


# -- the previews' settings (issue 11, item 14) ----------------------------------------
def test_settings_set_length_activation_frequency_and_duration(models):
    m = models["intramuscular-fes"]
    lpath = m.spec.muscle["Lpath"]
    s = P.ProtocolSettings(activation=0.5, length=0.9, length_unit="Lpath", frequency=20, duration=0.7)
    r = P.run_with_settings(m, "tetanus", s)
    assert r.time[-1] == pytest.approx(0.7)
    np.testing.assert_allclose(r.length, 0.9 * lpath / 100)
    assert r.activation.max() == pytest.approx(0.5) and np.all(r.frequency == 20)
    assert r.activation[r.time > 0.41].max() == 0          # the stimulus ends 0.3 s before the end
    cm = P.run_with_settings(m, "twitch", P.ProtocolSettings(length=0.9 * lpath, length_unit="cm"))
    np.testing.assert_allclose(cm.length, 0.9 * lpath / 100)
    # a protocol ignores what it does not take; the optimal length is the default
    sweep = P.ProtocolSettings(length=3, length_unit="cm", duration=5).options("force-length", m)
    assert sweep == {}
    assert P.ProtocolSettings(activation=0.4).options("sine-activation", m) == {"mean": 0.2, "amplitude": 0.2}


@pytest.mark.parametrize("bad, word", [(dict(activation=1.5), "activation"), (dict(duration=0), "duration"),
                                       (dict(frequency=float("nan")), "frequency"),
                                       (dict(length=-1, length_unit="cm"), "length"),
                                       (dict(length=1, length_unit="mm"), "length unit")])
def test_settings_refuse_values_outside_their_limits(models, bad, word):
    with pytest.raises(ValueError, match=word):
        P.run_with_settings(models["natural-continuous"], "tetanus", P.ProtocolSettings(**bad))


def test_settings_apply_the_manuals_input_advice(models):
    m = models["natural-continuous"]
    r = P.run_with_settings(m, "tetanus", P.ProtocolSettings(activation=0.25, activation_exponent=0.5))
    assert r.activation.max() == pytest.approx(0.5)
    plain = P.run_with_settings(m, "stretch", P.ProtocolSettings())
    smooth = P.run_with_settings(m, "stretch", P.ProtocolSettings(smooth_length=5.0))
    assert np.max(np.abs(smooth.length - plain.length)) > 1e-5        # the ramp's corners rounded
    assert np.max(np.abs(np.diff(smooth.length, 2))) < 0.1 * np.max(np.abs(np.diff(plain.length, 2)))
    # constant lengths are left alone (a sweep runs); a refused value names the setting
    sweep = P.run_with_settings(m, "force-length", P.ProtocolSettings(smooth_length=5.0, activation_exponent=0.5))
    assert sweep.is_sweep and len(sweep.x) == 25
    with pytest.raises(ValueError, match="exponent"):
        P.ProtocolSettings(activation_exponent=1.5).check()
    with pytest.raises(ValueError, match="half the row rate"):
        P.run_with_settings(m, "stretch", P.ProtocolSettings(smooth_length=5000))
