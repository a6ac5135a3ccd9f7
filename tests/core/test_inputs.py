"""The model's inputs (SPEC 1.5), one set of rules for step, simulate,
simulate_batch and the exported model."""
import math

import numpy as np
import pytest

import vm_core
from vm_core import shipped
from vm_core.model import ModelError, simulate_batch
from vm_core.model.inputs import MAX_SPAN_S, MAX_STEP_S, MIN_STEP_S


@pytest.fixture(scope="module")
def mdb():
    return vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))


@pytest.fixture
def model(mdb):
    m = vm_core.build_model(mdb, "Brachialis", recruitment="natural-continuous")
    m.reset(0.145)
    return m


def test_limits_are_named_constants():
    assert (MAX_STEP_S, MAX_SPAN_S, MIN_STEP_S) == (10.0, 1e5, 1e-12)


@pytest.mark.parametrize("dt,needle", [(1e300, "and 10 s"), (10.5, "and 10 s"), (5e-324, "between 1e-12"),
                                       (0.0, "between"), (-1e-3, "between"), (math.nan, "finite"),
                                       (math.inf, "finite")])
def test_step_refuses_bad_steps_and_keeps_going(model, dt, needle):
    before = model.get_state()
    with pytest.raises(ModelError, match=needle):
        model.step(dt, 0.145, 0.5)
    assert np.array_equal(model.get_state()["y"], before["y"])      # nothing was poisoned
    f = model.step(1e-3, 0.145, 0.5)
    assert math.isfinite(f) and f > 0


@pytest.mark.parametrize("length", [0.0, -0.1, math.nan, math.inf])
def test_length_must_be_finite_and_positive(model, length):
    with pytest.raises(ModelError, match="length"):
        model.step(1e-3, length, 0.5)
    with pytest.raises(ModelError, match="length"):
        model.reset(length)
    with pytest.raises(ModelError, match="length"):
        model.simulate([0, 1e-3], [0.145, length], [0, 0])


def test_activation_is_clipped_and_frequency_checked(mdb, model):
    a = model.copy()
    assert model.step(1e-3, 0.145, 7.0) == a.step(1e-3, 0.145, 1.0)
    fes = vm_core.build_model(mdb, "Brachialis", recruitment="intramuscular-fes")
    for bad in (-1.0, math.nan):
        with pytest.raises(ModelError, match="frequency"):
            fes.reset(0.145, 0.0, bad)
        fes.reset(0.145)
        with pytest.raises(ModelError, match="frequency"):
            fes.step(1e-3, 0.145, 0.5, bad)
        with pytest.raises(ModelError, match="frequency"):
            fes.simulate([0, 1e-3], [0.145, 0.145], [0, 0], [10, bad])


def test_trace_rules(model):
    with pytest.raises(ModelError, match="at most 10 s"):
        model.simulate([0, 1e300], [0.145, 0.145], [0, 0])     # issue 12: used to give zero force
    with pytest.raises(ModelError, match="at most 100000 s"):
        model.simulate(np.arange(0, 1.1e5, 10.0), np.full(11000, 0.145), np.zeros(11000))
    with pytest.raises(ModelError, match="strictly increasing"):
        model.simulate([0, 1e-3, 1e-3], [0.145] * 3, [0] * 3)
    with pytest.raises(ModelError, match="mode must be"):
        model.simulate([0, 1e-3], [0.145] * 2, [0] * 2, mode="bogus")
    with pytest.raises(ModelError, match="length must be > 0"):
        simulate_batch([model], [0, 1e-3], [0.145, -1], [0, 0])
    with pytest.raises(ModelError, match="at most 10 s"):
        simulate_batch([model], [0, 11], [0.145, 0.145], [0, 0])


def test_step_loop_span_limit(model):
    model._time = MAX_SPAN_S - 5.0           # a loop that has run for almost 1e5 s
    model.step(5.0, 0.145, 0.0)
    with pytest.raises(ModelError, match="reset"):
        model.step(1e-3, 0.145, 0.0)


@pytest.mark.parametrize("kw", [dict(hmax=0), dict(hmax=-1e-3), dict(hmax=math.nan), dict(hmax=11),
                                dict(mode="bogus")])
def test_model_options_refused(mdb, kw):
    with pytest.raises(ModelError, match="hmax|mode"):
        vm_core.build_model(mdb, "Brachialis", **kw)
    with pytest.raises(ModelError, match="hmax|mode"):
        vm_core.build_model(mdb, "Brachialis").copy(**kw)
