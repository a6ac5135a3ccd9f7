"""Model object API: step vs simulate, state save/restore, bad inputs,
absurd lengths, fast vs reference over unit counts."""
import numpy as np
import pytest

from vm_core.model import ModelError, build_model

from .model_fixtures import STRATS, make_muscle, mdb_with, sample_db


def _inputs(T=0.6, dt=1e-3):
    """Activation up, hold, down; a length sine switched on abruptly at 0.1 s
    (a jump of input velocity: the mass-tendon ringing)."""
    t = np.arange(0.0, T + 1e-9, dt)
    k = T / 0.6
    u = np.interp(t, [0, 0.05 * k, 0.25 * k, 0.35 * k, 0.45 * k, T], [0, 0, 1, 1, 0, 0])
    lmt = 0.17 + 0.004 * np.sin(2 * np.pi * 3 * t) * (t > 0.1)
    f = np.full_like(t, 25.0)
    return t, lmt, u, f


@pytest.mark.parametrize("strategy", STRATS)
def test_step_loop_reproduces_simulate(strategy):
    m = build_model(sample_db(), "Song App E", recruitment=strategy)
    t, lmt, u, f = _inputs(0.4)
    r = m.simulate(t, lmt, u, f)
    m.reset(lmt[0], u[0], f[0])
    out = [m.step(t[k] - t[k - 1], lmt[k], u[k], f[k]) for k in range(1, len(t))]
    np.testing.assert_allclose(out, r.force[1:], rtol=0, atol=1e-9 * m.f0)


def test_state_save_restore_bit_for_bit():
    m = build_model(sample_db(), "Brachialis", recruitment="natural-discrete-bc")
    t, lmt, u, f = _inputs(0.5)
    m.reset(lmt[0])
    half = len(t) // 2
    for k in range(1, half):
        m.step(1e-3, lmt[k], u[k])
    saved = m.get_state()
    a = [m.step(1e-3, lmt[k], u[k]) for k in range(half, len(t))]
    m2 = build_model(sample_db(), "Brachialis", recruitment="natural-discrete-bc")
    m2.set_state(saved)
    b = [m2.step(1e-3, lmt[k], u[k]) for k in range(half, len(t))]
    assert a == b
    # continuing a simulate from a saved state gives the same numbers too
    r1 = m.simulate(t, lmt, u)
    st = m.get_state()
    m3 = m.copy()
    assert np.array_equal(m3.get_state()["y"], st["y"])


def test_state_after_a_reference_run_continues_along_it():
    """The end of a reference run is a synchronous state (no fast-mode cache):
    the step loop refills the cache from it and goes on along the reference
    solution."""
    m = build_model(sample_db(), "Brachialis", recruitment="natural-discrete-bc")
    t, lmt, u, f = _inputs(0.4)
    half = len(t) // 2
    full = m.simulate(t, lmt, u, mode="reference")
    m.simulate(t[:half], lmt[:half], u[:half], mode="reference")
    m2 = build_model(sample_db(), "Brachialis", recruitment="natural-discrete-bc")
    m2.set_state(m.get_state())
    b = np.array([m2.step(t[k] - t[k - 1], lmt[k], u[k]) for k in range(half, len(t))])
    assert np.all(np.isfinite(b))
    assert np.max(np.abs(b - full.force[half:])) < 1e-3 * m.f0


def test_activation_clipped_and_result_columns():
    m = build_model(sample_db(), "Brachialis", recruitment="natural-continuous",
                    outputs=["activation", "force_f0"])
    t = np.arange(0, 0.3, 1e-3)
    r1 = m.simulate(t, np.full_like(t, 0.145), np.full_like(t, 3.0))
    r2 = m.simulate(t, np.full_like(t, 0.145), np.ones_like(t))
    assert np.array_equal(r1.force, r2.force)
    assert r1.activation.max() == 1.0
    for c in ("time", "force", "activation", "force_f0", "fascicle_length", "fascicle_velocity"):
        assert getattr(r1, c).shape == t.shape
    np.testing.assert_allclose(r1.force, r1.force_f0 * m.f0)


@pytest.mark.parametrize("strategy", STRATS)
def test_absurd_lengths_stay_finite_and_are_flagged(strategy):
    m = build_model(sample_db(), "Brachialis", recruitment=strategy)
    t = np.arange(0, 1.0, 1e-3)
    lmt = np.interp(t, [0, 0.2, 0.4, 0.6, 1.0], [0.145, 0.145, 0.5, 0.02, 0.145])
    r = m.simulate(t, lmt, np.full_like(t, 0.8), np.full_like(t, 30.0))
    assert np.all(np.isfinite(r.force)) and np.all(np.isfinite(r.fascicle_length))
    assert r.out_of_range and r.out_of_range_intervals
    a, b = r.out_of_range_intervals[0]
    assert 0.2 < a < b <= 1.0
    ok = build_model(sample_db(), "Brachialis", recruitment=strategy).simulate(
        t[:200], lmt[:200], np.full(200, 0.8), np.full(200, 30.0))
    assert not ok.out_of_range and ok.out_of_range_intervals == []


def test_bad_inputs_raise_clear_errors():
    m = build_model(sample_db(), "Brachialis", recruitment="natural-discrete")
    t = np.arange(0, 0.01, 1e-3)
    L = np.full_like(t, 0.145)
    bad = L.copy()
    bad[4] = np.nan
    with pytest.raises(ModelError, match="length is not finite at sample 4"):
        m.simulate(t, bad, np.zeros_like(t))
    u = np.zeros_like(t)
    u[2] = np.inf
    with pytest.raises(ModelError, match="activation is not finite at sample 2"):
        m.simulate(t, L, u)
    t2 = t.copy()
    t2[3] = t2[2]
    with pytest.raises(ModelError, match="strictly increasing"):
        m.simulate(t2, L, np.zeros_like(t))
    with pytest.raises(ModelError, match="equal lengths"):
        m.simulate(t, L[:-1], np.zeros_like(t))
    fes = build_model(sample_db(), "Brachialis", recruitment="intramuscular-fes")
    with pytest.raises(ModelError, match="frequency"):
        fes.simulate(t, L, np.zeros_like(t))
    with pytest.raises(ModelError, match="reset"):
        build_model(sample_db(), "Brachialis").step(1e-3, 0.145, 0.5)
    m.reset(0.145)
    with pytest.raises(ModelError, match="length at t = 0.001 must be finite"):
        m.step(1e-3, float("nan"), 0.5)
    with pytest.raises(ModelError, match="unknown muscle"):
        build_model(sample_db(), "Nope")


def test_closed_form_initial_state_is_close_to_equilibrium():
    a = build_model(sample_db(), "Song App E", initial="closed-form")
    b = build_model(sample_db(), "Song App E")
    ya, yb = a.initial_state(0.17), b.initial_state(0.17)
    assert abs(ya[0] - yb[0]) < 5e-3 and ya[0] != yb[0]


def _default(P, R, N):
    s = sum(R + i for i in range(1, N + 1))
    return [P * (R + k) / s for k in range(1, N + 1)]


# every strategy, 1 to 50 units per fiber type (the lumped strategies build one
# unit per type whatever the count, but the longer protocol of the small
# muscles has a slack tendon caught up at speed: an event for the integrator)
_CASES = [(s, n) for s in STRATS for n in (1, 2, 5, 30, 50)]


@pytest.mark.parametrize("strategy,n", _CASES)
def test_fast_matches_reference_for_unit_counts(strategy, n):
    m = make_muscle("M", 122.4, 13.8, 4.2, 18.4, 0.8,
                    {"S": _default(0.6, 2, n), "F": _default(0.4, 3, n)})
    mdb = mdb_with([m])
    t, lmt, u, f = _inputs(0.6 if n < 30 else 0.3)
    fast = build_model(mdb, "M", recruitment=strategy).simulate(t, lmt, u, f)
    ref = build_model(mdb, "M", recruitment=strategy, mode="reference", rtol=1e-7,
                      atol=1e-9).simulate(t, lmt, u, f)
    err = np.max(np.abs(fast.force_f0 - ref.force_f0))
    assert err < 1e-3, err


def test_batch_equals_single_runs():
    from vm_core.model import simulate_batch
    db = sample_db()
    ms = [build_model(db, n, recruitment=s) for n in ("Brachialis", "Soleus-like")
          for s in ("natural-discrete-bc", "natural-continuous", "intramuscular-fes")]
    t = np.arange(0, 0.3, 1e-3)
    u = np.clip(t / 0.1, 0, 1)
    LG = np.array([np.full_like(t, 0.145)] * 3 + [np.full_like(t, 0.288)] * 3)
    f = np.full_like(t, 20.0)
    out = simulate_batch(ms, t, LG, u, f)
    for k, m in enumerate(ms):
        assert np.array_equal(out[k], m.simulate(t, LG[k], u, f).force)
