"""The C kernel's binding refuses bad arrays, indices and states with a
ValueError naming the argument (never a crash), directly, through the Model
API and through a crafted model file."""
import dataclasses
import json

import numpy as np
import pytest

from vm_core.errors import FileFormatError
from vm_core.model import Model, ModelError, build_model, export_models, load_model
from vm_core.model import _vmkernel as CK

from .model_fixtures import sample_db


def _arrays(strategy="natural-discrete"):
    m = build_model(sample_db(), "Brachialis", recruitment=strategy)
    return m, m.spec.arrays()


def test_bad_model_arrays_name_the_argument():
    _, (G, TP, UT, UP, UTHR) = _arrays()
    CK.KernelModel(G, TP, UT, UP, UTHR)      # the good ones build
    cases = [
        ("G", (G[:-1], TP, UT, UP, UTHR)),                       # wrong length
        ("G", (G.astype(np.float32), TP, UT, UP, UTHR)),         # wrong dtype
        ("TP", (G, TP[:, :-1].copy(), UT, UP, UTHR)),
        ("TP", (G, [list(r) for r in TP], UT, UP, UTHR)),        # not an array
        ("UT", (G, TP, UT.astype(float), UP, UTHR)),
        ("UT", (G, TP, UT.astype(np.int32), UP, UTHR)),
        ("UP", (G, TP, UT, UP[:-1].copy(), UTHR)),               # shorter than the units
        ("UTHR", (G, TP, UT, UP, np.append(UTHR, 0.5))),
        ("TP", (G, TP[:, ::2], UT, UP, UTHR)),                   # not contiguous
    ]
    for name, args in cases:
        with pytest.raises(ValueError, match=f"^{name}:"):
            CK.KernelModel(*args)
    for bad in (-1, TP.shape[0], 1000000):
        ut = UT.copy()
        ut[2] = bad
        with pytest.raises(ValueError, match=f"UT: unit 2 has fiber-type index {bad}"):
            CK.KernelModel(G, TP, ut, UP, UTHR)
    g = G.copy()
    g[0] = np.nan
    with pytest.raises(ValueError, match="G: value 0 is not finite"):
        CK.KernelModel(g, TP, UT, UP, UTHR)
    g = G.copy()
    g[16] = 7.0
    with pytest.raises(ValueError, match="G: strategy"):
        CK.KernelModel(g, TP, UT, UP, UTHR)


def test_bad_buffers_of_a_run_name_the_argument():
    _, (G, TP, UT, UP, UTHR) = _arrays()
    km = CK.KernelModel(G, TP, UT, UP, UTHR)
    with pytest.raises(ValueError, match="hmax"):
        CK.KernelSim(km, 0.0)
    s = CK.KernelSim(km, 1e-3)
    s.reset(14.5, 0.0, 0.0, True)
    t = np.arange(0, 0.01, 1e-3)
    x = np.full_like(t, 14.5)
    z = np.zeros_like(t)
    out = [np.empty_like(t) for _ in range(3)]
    s.run(t, x, z, z, *out)
    with pytest.raises(ValueError, match="^length:"):
        s.run(t, x[:-1], z, z, *out)
    with pytest.raises(ValueError, match="^out_velocity:"):
        s.run(t, x, z, z, out[0], out[1], np.empty(3))
    with pytest.raises(ValueError, match="^activation: expected dtype float64"):
        s.run(t, x, z.astype(np.float32), z, *out)
    y = np.empty(km.state_size)
    with pytest.raises(ValueError, match="^y:"):
        km.init_state(14.5, True, y[:-1])
    with pytest.raises(ValueError, match="^dy:"):
        km.rhs(0.0, y, t, x, z, z, np.empty(2), None)
    with pytest.raises(ValueError, match="^J:"):
        km.rhs(0.0, y, t, x, z, z, np.empty(km.state_size), np.empty(4))
    with pytest.raises(ValueError, match="^sims: item 1"):
        CK.batch_run([s, "x"], t, x, z, z, *out, 1)
    with pytest.raises(ValueError, match="^length:"):
        CK.batch_run([s], t, np.append(x, 1.0), z, z, *out, 1)


def test_bad_states_are_refused_and_leave_the_model_running():
    m = build_model(sample_db(), "Brachialis", recruitment="natural-discrete")
    m.reset(0.145)
    for _ in range(20):
        m.step(1e-3, 0.145, 0.5)
    st = m.get_state()
    ref = [m.copy().step(1e-3, 0.145, 0.5) for _ in range(1)]

    def refused(state, match):
        with pytest.raises(ValueError, match=match):
            m.set_state(state)
    for key, match in (("y", "state y: expected"), ("cache", "state cache: expected"),
                       ("plan", "state plan: expected")):
        bad = dict(st)
        bad[key] = np.asarray(st[key])[:-1]
        refused(bad, match)
    bad = dict(st)
    bad["y"] = st["y"].copy()
    bad["y"][3] = np.nan
    refused(bad, "state y: value 3 is not finite")
    refused(dict(st, version="vm-kernel-0"), "version")
    refused({k: v for k, v in st.items() if k != "version"}, "version")
    refused("not a state", "expected a dict")
    other = build_model(sample_db(), "Soleus-like", recruitment="natural-discrete")
    other.reset(0.288)
    refused(other.get_state(), "another muscle")
    bc = build_model(sample_db(), "Brachialis", recruitment="natural-discrete-bc")
    bc.reset(0.145)
    refused(bc.get_state(), "strategy")
    with pytest.raises(ValueError, match="another muscle"):
        m.simulate(np.arange(0, 0.01, 1e-3), np.full(10, 0.145), np.zeros(10),
                   state=other.get_state())
    # nothing of the refused states reached the model: it continues as saved
    assert m.step(1e-3, 0.145, 0.5) == ref[0]


def _crafted(tmp_path, edit):
    p = tmp_path / "m.json"
    export_models(sample_db(), ["Brachialis"], p, recruitment="natural-discrete")
    doc = json.loads(p.read_text())
    edit(doc["muscles"][0]["units"])
    p.write_text(json.dumps(doc))
    return p


# A crafted file is refused by the core's model-file checks, naming the field;
# the binding's own checks (above) stand behind them for a spec built otherwise.
def test_crafted_model_file_with_a_bad_unit_index_is_refused(tmp_path):
    def edit(u):
        u["type"][0] = 1000000
    with pytest.raises((ValueError, FileFormatError), match=r"units\.type\[0\] = 1000000"):
        load_model(_crafted(tmp_path, edit))
    spec = _spec(unit_type=[1000000] + _spec().unit_type[1:])
    with pytest.raises(ModelError, match="UT: unit 0 has fiber-type index 1000000"):
        Model(spec)


def test_crafted_model_file_with_a_short_pcsa_list_is_refused(tmp_path):
    def edit(u):
        u["pcsa"] = u["pcsa"][:-1]
    with pytest.raises((ValueError, FileFormatError), match="pcsa"):
        load_model(_crafted(tmp_path, edit))
    spec = _spec(unit_pcsa=_spec().unit_pcsa[:-1])
    with pytest.raises(ModelError, match="UP: .* unit PCSA values for"):
        Model(spec)


def _spec(**changes):
    """Brachialis' spec with *changes* (a spec built by code, not from a file)."""
    spec = build_model(sample_db(), "Brachialis", recruitment="natural-discrete").spec
    return dataclasses.replace(spec, **changes)


def test_model_errors_are_model_errors():
    _, (G, TP, UT, UP, UTHR) = _arrays()
    with pytest.raises(ModelError, match="hmax"):
        build_model(sample_db(), "Brachialis", hmax=-1.0)
