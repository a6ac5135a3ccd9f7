"""Both integrators against the 36 independent reference traces."""
import os

import numpy as np
import pytest

from .model_fixtures import TRACES, trace, trace_run

FILES = sorted(p.name for p in TRACES.glob("*.csv")) if TRACES.is_dir() else []
# The reference mode is slow (an adaptive solver through every rise/fall
# switch); by default it runs on every ramp-hold trace plus one trace of each
# other protocol per strategy.  VM_FULL_REFERENCE=1 runs all 36.
_EXTRA = {"Soleus-like.natural-discrete-bc.sine-activation.csv",
          "Song_App_E.natural-discrete.sine-length.csv",
          "Brachialis.natural-continuous.sine-length.csv",
          "Soleus-like.intramuscular-fes.sine-activation.csv"}
REF_FILES = FILES if os.environ.get("VM_FULL_REFERENCE") else [
    f for f in FILES if f.endswith("ramp-hold.csv") or f in _EXTRA]

pytestmark = pytest.mark.skipif(not FILES, reason="reference traces not found")


@pytest.mark.parametrize("fname", FILES)
def test_fast_mode_within_1e3_F0(fname):
    f0, r = trace_run(fname, "fast")
    a = trace(fname)
    err = np.max(np.abs(r.force - a["force"])) / f0
    assert err < 1e-3, f"{fname}: max |fast - trace| = {err:.3g} F0"
    # fascicle length too (not required, but a wrong state would show here)
    assert np.max(np.abs(r.fascicle_length - a["fascicle_length"])) < 1e-3
    assert np.all(np.isfinite(r.force))


@pytest.mark.parametrize("fname", REF_FILES)
def test_reference_mode_within_1e5_F0(fname):
    f0, r = trace_run(fname, "reference")
    a = trace(fname)
    err = np.max(np.abs(r.force - a["force"])) / f0
    assert err < 1e-5, f"{fname}: max |reference - trace| = {err:.3g} F0"


@pytest.mark.parametrize("fname", [f for f in REF_FILES if "ramp-hold" in f])
def test_fast_and_reference_agree(fname):
    f0, rf = trace_run(fname, "fast")
    f0, rr = trace_run(fname, "reference")
    assert np.max(np.abs(rf.force - rr.force)) / f0 < 1e-3
