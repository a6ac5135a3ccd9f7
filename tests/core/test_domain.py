"""The model's domain (SPEC 1.4, 1.5): the plausible ranges hold every
shipped value with a factor of 10 to spare, and every model that builds gives
finite, non-negative forces (parameters drawn from the whole of each range)."""
from types import SimpleNamespace

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, seed, settings, strategies as st

import vm_core
from vm_core import shipped
from vm_core.domain import (FIBER_RANGE_NAMES, GENERAL_RANGE_NAMES, MUSCLE_RANGE_NAMES, PLAUSIBLE,
                            range_table_markdown)
from vm_core.model import Model, ModelError, ModelSpec
from vm_core.muscles import muscle_lmax


def _shipped_values():
    vals = {}
    for name in (shipped.FELINE, shipped.HUMAN):
        db = vm_core.load(shipped.path(name))
        for ft in db.fiber_types:
            for k in FIBER_RANGE_NAMES:
                if k == "TS" and not ft.has_sag or k in ("VY", "TY") and not ft.has_yield:
                    continue
                vals.setdefault(k, []).append(getattr(ft, k))
        for k in GENERAL_RANGE_NAMES:
            vals.setdefault(k, []).append(getattr(db.general, k))
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    for m in mdb.muscles:
        for k in MUSCLE_RANGE_NAMES:
            vals.setdefault(k, []).append(getattr(m, k))
        vals.setdefault("L0T/L0", []).append(m.L0T / m.L0)
        vals.setdefault("Lmax", []).append(mdb.derived(m).lmax)
    return vals


@pytest.mark.parametrize("name", list(PLAUSIBLE))
def test_each_range_holds_the_shipped_values_with_a_factor_of_10(name):
    lo, hi = PLAUSIBLE[name][:2]
    for v in _shipped_values()[name]:
        if name == "Ur":            # bounded by the entry rule 0 < Ur < 1
            assert lo <= v / 10 and v < hi < 1
        elif v > 0:
            assert lo <= v / 10 and hi >= v * 10, (name, v)
        elif v < 0:
            assert lo <= v * 10 and hi >= v / 10, (name, v)
        else:
            assert lo <= 0 <= hi


def test_readme_prints_the_table():
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    assert range_table_markdown() in readme


def test_out_of_range_values_are_refused_naming_the_field(tmp_path):
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    for attr, bad in (("k1", 1e-300), ("kT", 0.0), ("cT", 0.0)):
        setattr(mdb.fiber_type_db.general, attr, bad)
        with pytest.raises(ModelError, match=f"{attr} = {bad!r} refused"):
            vm_core.build_model(mdb, "Brachialis")
        mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    for attr, bad in (("FL_beta", 1e300), ("FL_omega", 1e-300), ("Tf3", 0.0), ("Vmax", 1.0)):
        ft = mdb.fiber_type_db["S"]
        old = getattr(ft, attr)
        setattr(ft, attr, bad)
        with pytest.raises(ModelError, match=f"fiber type 'S': {attr}"):
            vm_core.build_model(mdb, "Brachialis")
        setattr(ft, attr, old)
    mdb.muscles[0].L0 = 1e-300
    with pytest.raises(ModelError, match="L0"):
        vm_core.build_model(mdb, "Brachialis")


def _range(name):
    lo, hi = PLAUSIBLE[name][:2]
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def model_specs(draw):
    g = {k: draw(_range(k)) for k in GENERAL_RANGE_NAMES}
    g["sarcomere_length"] = 2.4
    mus = {k: draw(_range(k)) for k in ("mass", "L0", "Ur")}
    mus["L0T"] = mus["L0"] * draw(_range("L0T/L0"))
    lse = muscle_lmax(0.0, 1.0, -1.0, SimpleNamespace(**g))     # the tendon length at Lmax, L0T units
    mus["Lpath"] = mus["L0"] * draw(_range("Lmax")) + mus["L0T"] * lse
    for k in ("L0T", "Lpath"):
        lo, hi = PLAUSIBLE[k][:2]
        mus[k] = min(max(mus[k], lo), hi)
    nt = draw(st.integers(1, 3))
    types = []
    for i in range(nt):
        t = {k: draw(_range(k)) for k in FIBER_RANGE_NAMES}
        if t["fmin"] >= t["fmax"]:
            t["fmin"] = t["fmax"] * draw(st.floats(0, 0.99))
        t.update(name=f"T{i}", rank=float(i), fraction=1.0 / nt)
        types.append(t)
    strategy = draw(st.sampled_from(["natural-discrete-bc", "natural-discrete", "natural-continuous",
                                     "intramuscular-fes"]))
    if strategy.startswith("natural-discrete"):
        k = draw(st.integers(1, 3))
        ut = [i for i in range(nt) for _ in range(k)]
        up = [1.0 / len(ut)] * len(ut)
        thr = [max(0.001, mus["Ur"] * (j + 1) / len(ut)) for j in range(len(ut))]
    else:
        ut, up = list(range(nt)), [1.0 / nt] * nt
        thr = [0.001] + [max(0.001, mus["Ur"] * i / nt) for i in range(1, nt)]
    return ModelSpec("drawn", strategy, mus, g, types, ut, up, thr)


@st.composite
def inputs(draw, spec):
    """SPEC 1.5 inputs: any length > 0, any activation, frequency >= 0, steps up to 10 s (short traces)."""
    n = draw(st.integers(2, 8))
    dts = draw(st.lists(st.sampled_from([1e-9, 1e-4, 1e-3, 1e-2, 0.3, 9.99]), min_size=n - 1, max_size=n - 1))
    t = np.concatenate([[0.0], np.cumsum(dts)])
    m = spec.muscle
    near = (m["L0"] + m["L0T"]) / 100
    lengths = st.one_of(st.floats(0.5 * near, 1.5 * near), st.sampled_from([1e-6, m["Lpath"] / 100, 2 * near]))
    L = np.array(draw(st.lists(lengths, min_size=n, max_size=n)))
    u = np.array(draw(st.lists(st.floats(-1, 2), min_size=n, max_size=n)))
    f = np.array(draw(st.lists(st.floats(0, 1000), min_size=n, max_size=n)))
    return t, L, u, f


@st.composite
def envelope_inputs(draw, spec):
    """Inputs of SPEC 1.5's accuracy envelope: 1 ms rows, length between L0T + 0.6 L0 and Lpath,
    speed at most 4 L0/s, activation ramps, holds and steps, frequency 0..100 pps."""
    m = spec.muscle
    n = draw(st.integers(20, 150))
    t = np.arange(n) * 1e-3
    lo, hi = (m["L0T"] + 0.6 * m["L0"]) / 100, m["Lpath"] / 100
    assume(hi > lo)                 # else no input lies in the envelope
    base = draw(st.floats(lo, hi))
    amp = min(hi - base, base - lo) * draw(st.floats(0, 1))
    w = min(4 * m["L0"] / 100 / amp, 1e4) if amp > 1e-9 else 0.0      # speed <= 4 L0/s
    L = base + amp * np.sin(draw(st.floats(0, 1)) * w * t)
    a = draw(st.floats(0, 1))
    u = draw(st.sampled_from([np.clip(t / t[-1] * 2 * a, 0, 1), np.full(n, a), np.where(t > t[-1] / 2, a, 0.0)]))
    f = np.full(n, draw(st.floats(0, 100)))
    return t, L, u, f


def _runs_finite(spec, t, L, u, f):
    model = Model(spec)             # the fast mode
    r = model.simulate(t, L, u, f if model.needs_frequency else None)
    assert not any("non-finite" in w for w in r.warnings), r.warnings
    assert np.all(np.isfinite(r.force)) and np.all(r.force >= 0)


NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]


KERNEL_CASES = Path(__file__).resolve().parent / "data" / "kernel_domain_cases.json"


@pytest.mark.parametrize("case", json.loads(KERNEL_CASES.read_text(encoding="utf-8")), ids=lambda c: c["label"])
def test_models_found_by_the_draws_stay_finite(case):
    """Regression: a negative linearised activation weight times the huge PE2 force of a very short
    fascicle made a large pulling force and the kernel's Newton diverged (vm_fast.c lv_force)."""
    spec = ModelSpec.from_dict(case["model"])          # valid: every value in its range
    _runs_finite(spec, *(np.array(case[k]) for k in ("time", "length", "activation", "frequency")))


@seed(11)
@settings(max_examples=400, deadline=None, phases=NO_SHRINK, database=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_every_model_that_builds_is_finite_on_the_accuracy_envelope_inputs(data):
    spec = data.draw(model_specs())
    try:
        spec.validate()
    except ModelError:
        return                      # does not build (e.g. Lmax pushed out of its range by the clamps)
    _runs_finite(spec, *data.draw(envelope_inputs(spec)))


@seed(12)
@settings(max_examples=60, deadline=None, phases=NO_SHRINK, database=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_every_model_that_builds_gives_finite_non_negative_forces(data):
    """Any SPEC 1.5 input (lengths near zero and at Lpath, jumps, steps up to 10 s)."""
    spec = data.draw(model_specs())
    try:
        spec.validate()
    except ModelError:
        return
    _runs_finite(spec, *data.draw(inputs(spec)))
