"""FMI 2.0 co-simulation FMU export (SPEC 8), checked with FMPy, a client
none of us wrote.

FMUs are compiled once per session (one per muscle and strategy, cached).
The 36 reference traces at a 0.1 ms communication step take about a minute
and a half; by default one trace per strategy runs (VM_FMU_ALL_TRACES=1 runs
all 36).
"""
from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import textwrap
import zipfile
import xml.etree.ElementTree as ET
from functools import lru_cache
from importlib import resources

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,  # noqa: E402
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.simulation import Input  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from vm_core.cli import main as cli_main  # noqa: E402
from vm_core.model import build_model  # noqa: E402
from vm_core.model import fmu as F  # noqa: E402
from vm_core.model.spec import OUTPUTS  # noqa: E402

from .model_fixtures import TRACE_MUSCLES, TRACES, sample_db, trace  # noqa: E402

HAVE_CC = F.find_compiler() is not None
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler on this machine")
TRACE_FILES = sorted(p.name for p in TRACES.glob("*.csv")) if TRACES.is_dir() else []
DEFAULT_TRACES = ["Brachialis.natural-discrete.sine-length.csv",
                  "Song_App_E.natural-discrete-bc.ramp-hold.csv",
                  "Soleus-like.natural-continuous.sine-activation.csv",
                  "Brachialis.intramuscular-fes.ramp-hold.csv"]
RUN_TRACES = TRACE_FILES if os.environ.get("VM_FMU_ALL_TRACES") else [
    f for f in DEFAULT_TRACES if f in TRACE_FILES]


# ---------------------------------------------------------------------------------
# FMUs of the trace muscles (compiled once per session)
# ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fmus")


_FMU_ROOT = []
_SESSION_FMUS = [("Brachialis", "natural-discrete"), ("Brachialis", "intramuscular-fes"),
                 ("Song App E", "natural-discrete-bc"), ("Soleus-like", "natural-continuous")]


@lru_cache(maxsize=None)
def _fmu(muscle: str, strategy: str) -> tuple:
    """(path of the FMU, the same model in Python) for a trace muscle."""
    mdb = sample_db()
    path = _FMU_ROOT[0] / f"{muscle.replace(' ', '_')}.{strategy}.fmu"
    res = F.export_fmu(mdb, muscle, path, recruitment=strategy, outputs=list(OUTPUTS))
    assert res.binary, res.message
    return str(path), build_model(mdb, muscle, recruitment=strategy, outputs=list(OUTPUTS))


@pytest.fixture(scope="module")
def fmus(fmu_dir):
    if not HAVE_CC:
        pytest.skip("no C compiler on this machine")
    _FMU_ROOT[:] = [fmu_dir]
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(2) as pool:     # compiling runs in subprocesses: two at once
        list(pool.map(lambda ms: _fmu(*ms), _SESSION_FMUS))
    yield _fmu
    _fmu.cache_clear()
    _trace_run.cache_clear()


def _signals(a, t_end=None, fes=False):
    n = len(a["time"]) if t_end is None else int(np.searchsorted(a["time"], t_end + 1e-12))
    names = ["time", "length", "activation"] + (["frequency"] if fes else [])
    return np.array(list(zip(*(a[c][:n] for c in names))), dtype=[(c, float) for c in names])


def _simulate(path, sig, step, outputs=("force", "length", "activation")):
    stop = float(sig["time"][-1])
    return fmpy.simulate_fmu(path, input=sig, output_interval=step, stop_time=stop,
                             output=list(outputs))


# ---------------------------------------------------------------------------------
# logging callbacks that keep the messages
# ---------------------------------------------------------------------------------
class Slave:
    """An FMPy FMU2Slave with a logger that keeps the FMU's messages."""

    def __init__(self, unzipped, name="instance"):
        md = read_model_description(unzipped)
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = []
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        self._cb = cb
        self.f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.f.instantiate(callbacks=cb)

    def _log(self, env, name, status, category, message):
        self.messages.append((status, message.decode("utf-8")))

    def start(self, length=None, activation=0.0):
        self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()
        if length is not None:
            self.set(length=length, activation=activation)
        self.f.exitInitializationMode()

    def set(self, **values):
        self.f.setReal([self.vr[k] for k in values], list(values.values()))

    def get(self, *names):
        return self.f.getReal([self.vr[n] for n in names])

    def free(self):
        self.f.terminate()
        self.f.freeInstance()


# ---------------------------------------------------------------------------------
# the archive
# ---------------------------------------------------------------------------------
def test_identifier_rule():
    assert F.model_identifier("Brachialis") == "Brachialis"
    assert F.model_identifier("Flexor digitorum (manual)") == "Flexor_digitorum__manual_"
    assert F.model_identifier("2nd head") == "vm_2nd_head"
    assert F.model_identifier("_x") == "vm__x"
    assert F.model_identifier("Müskel-1") == "M_skel_1"


@needs_cc
def test_export_validates_and_carries_binary_sources_and_units(fmus):
    path, model = fmus("Brachialis", "intramuscular-fes")
    assert validate_fmu(path) == []
    md = read_model_description(path)
    ident = md.coSimulation.modelIdentifier
    assert ident == "Brachialis"
    cs = md.coSimulation
    assert cs.canInterpolateInputs and cs.canGetAndSetFMUstate
    assert cs.canHandleVariableCommunicationStepSize
    assert md.modelExchange is None and md.fmiVersion == "2.0"
    assert (md.defaultExperiment.startTime, md.defaultExperiment.stopTime) == ("0", "2") or \
        (float(md.defaultExperiment.startTime), float(md.defaultExperiment.stopTime)) == (0.0, 2.0)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        assert f"binaries/linux64/{ident}.so" in names
        # the kernel's C files are those installed with the package
        csrc = resources.files("vm_core.model").joinpath("csrc")
        kernel = [p.name for p in csrc.iterdir() if p.name.endswith((".c", ".h"))
                  and "Python.h" not in p.read_text()]
        assert kernel
        for n in kernel:
            assert z.read(f"sources/{n}").decode() == csrc.joinpath(n).read_text()
        sources = sorted(n[len("sources/"):] for n in names if n.startswith("sources/") and n.endswith(".c"))
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    listed = [f.get("name") for f in root.find("CoSimulation").find("SourceFiles")]
    assert sorted(listed) == sources
    assert "model_data.c" in sources and "vm_fmi2.c" in sources
    v = {x.name: x for x in md.modelVariables}
    assert [x.name for x in md.modelVariables if x.causality == "input"] == ["length", "activation", "frequency"]
    assert [x.name for x in md.modelVariables if x.causality == "output"] == [
        "force", "activation_out", "force_f0", "fascicle_length", "fascicle_velocity"]
    m = sample_db()["Brachialis"]
    assert float(v["length"].start) == pytest.approx((m.L0 + m.L0T) / 100, rel=1e-15)
    assert float(v["activation"].start) == 0.0 and float(v["frequency"].start) == 0.0
    units = {"length": "m", "activation": "1", "frequency": "pps", "force": "N", "force_f0": "F0",
             "fascicle_length": "L0", "fascicle_velocity": "L0/s", "mass": "g", "L0": "cm",
             "L0T": "cm", "Lpath": "cm", "F0": "N", "Lmax": "L0"}
    for name, unit in units.items():
        assert v[name].unit == unit, name
    declared = {u.name for u in md.unitDefinitions}
    assert {x.unit for x in md.modelVariables} <= declared
    for name in ("mass", "L0", "L0T", "Lpath", "F0", "Lmax"):
        assert (v[name].causality, v[name].variability) == ("calculatedParameter", "fixed")


@needs_cc
def test_guid_follows_the_embedded_model(tmp_path, fmus):
    path, _ = fmus("Brachialis", "intramuscular-fes")
    mdb = sample_db()
    again = F.export_fmu(mdb, "Brachialis", tmp_path / "b.fmu", recruitment="intramuscular-fes",
                         outputs=list(OUTPUTS), compiler=None)
    assert again.guid == read_model_description(path).guid
    other = F.export_fmu(mdb, "Brachialis", tmp_path / "c.fmu", recruitment="natural-continuous",
                         compiler=None)
    assert other.guid != again.guid
    md = read_model_description(str(tmp_path / "c.fmu"))
    assert "frequency" not in {x.name for x in md.modelVariables}
    # the database's additional outputs (none here): force only
    assert [x.name for x in md.modelVariables if x.causality == "output"] == ["force"]


@needs_cc
def test_calculated_parameters_and_clipped_activation(fmus, tmp_path):
    path, model = fmus("Brachialis", "natural-discrete")
    d = fmpy.extract(path, unzipdir=str(tmp_path / "x"))
    s = Slave(d)
    try:
        m = sample_db()["Brachialis"]
        s.start(length=0.145)
        mass, L0, L0T, Lpath, f0, lmax = s.get("mass", "L0", "L0T", "Lpath", "F0", "Lmax")
        assert (mass, L0, L0T, Lpath) == (m.mass, m.L0, m.L0T, m.Lpath)
        assert f0 == model.f0 and lmax == model.lmax
        s.set(activation=1.7)
        assert s.get("activation_out") == [1.0]
        s.f.doStep(0.0, 1e-3)
        s.set(activation=-0.3)
        assert s.get("activation_out") == [0.0]
        assert s.messages == []
    finally:
        s.free()


# ---------------------------------------------------------------------------------
# a source FMU when no compiler is found; the printed command builds it
# ---------------------------------------------------------------------------------
@needs_cc
def test_source_fmu_and_the_printed_compiler_command(tmp_path, monkeypatch, capsys, fmus):
    ref_path, _ = fmus("Brachialis", "natural-discrete")
    empty = tmp_path / "empty-bin"
    empty.mkdir()
    db = tmp_path / "muscles.mat"
    sample_db().save(db)
    out = tmp_path / "src.fmu"
    with monkeypatch.context() as mp:
        mp.setenv("PATH", str(empty))
        mp.setenv("CC", str(empty / "no-such-cc"))
        assert F.find_compiler() is None
        capsys.readouterr()
        code = cli_main(["export", str(db), "--muscle", "Brachialis", "-o", str(out),
                         "--recruitment", "natural-discrete"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    with zipfile.ZipFile(out) as z:
        assert not [n for n in z.namelist() if n.startswith("binaries/")]
    assert validate_fmu(str(out)) == []
    lines = captured.err.splitlines()
    k = next(i for i, ln in enumerate(lines) if "run in the extracted folder" in ln)
    command = lines[k + 1].strip()
    folder = tmp_path / "src"
    with zipfile.ZipFile(out) as z:
        z.extractall(folder)
    # the printed command, exactly (binaries/ must exist: FMI's layout, made here)
    (folder / "binaries" / "linux64").mkdir(parents=True)
    r = subprocess.run(shlex.split(command), cwd=folder, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (folder / "binaries" / "linux64" / "Brachialis.so").is_file()
    a = trace("Brachialis.natural-discrete.sine-length.csv")
    sig = _signals(a, t_end=0.6)
    built = _simulate(str(folder), sig, 1e-3)
    ref = _simulate(ref_path, sig, 1e-3)
    assert np.array_equal(built["force"], ref["force"])


@needs_cc
@pytest.mark.skipif(shutil.which("cmake") is None, reason="FMPy builds source FMUs with cmake")
def test_fmpy_builds_the_source_fmu_from_its_listed_sources(tmp_path, fmus):
    """FMPy's own builder compiles exactly the SourceFiles of modelDescription.xml."""
    from fmpy.build import build_platform_binary
    ref_path, model = fmus("Brachialis", "natural-discrete")
    out = tmp_path / "src.fmu"
    F.export_fmu(sample_db(), "Brachialis", out, recruitment="natural-discrete",
                 outputs=list(OUTPUTS), compiler=None)
    folder = (tmp_path / "src").resolve()
    with zipfile.ZipFile(out) as z:
        z.extractall(folder)
    (tmp_path / "cmake-build").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "cmake-build")
    assert (folder / "binaries" / "linux64" / "Brachialis.so").is_file()
    sig = _signals(trace("Brachialis.natural-discrete.sine-length.csv"), t_end=0.6)
    built = _simulate(str(folder), sig, 1e-3)
    ref = _simulate(ref_path, sig, 1e-3)
    assert np.max(np.abs(built["force"] - ref["force"])) <= 1e-9 * model.f0


# ---------------------------------------------------------------------------------
# no Python of ours: FMPy in a subprocess in which vm_core cannot be imported
# ---------------------------------------------------------------------------------
_SUBPROCESS = textwrap.dedent("""
    import importlib.abc, sys
    class Refuse(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in ("vm_core", "vm_gui", "resources"):
                raise ImportError("this process must not use " + name)
    sys.meta_path.insert(0, Refuse())
    try:
        import vm_core
    except ImportError:
        pass
    else:
        raise SystemExit("vm_core was importable")
    import numpy as np, fmpy
    fmu, sig, step, out = sys.argv[1:5]
    sig = np.load(sig)
    res = fmpy.simulate_fmu(fmu, input=sig, output_interval=float(step),
                            stop_time=float(sig["time"][-1]),
                            output=["force", "length", "activation"])
    np.save(out, res)
""")


def _seen_input_run(model, sig, res):
    """Model.simulate fed what the FMU saw: each communication step from the
    values FMPy set at its start (FMPy's own interpolation of the table) to
    the values the FMU reports at its end (SPEC 8's extrapolation)."""
    t = res["time"]
    table = np.stack([sig["length"], sig["activation"]])
    forces = [None]
    state = None
    f0 = None
    for k in range(len(t) - 1):
        v = Input.interpolate(time=t[k], t=sig["time"], table=table)[0]
        lengths = np.array([v[0], res["length"][k + 1]])
        acts = np.array([v[1], res["activation"][k + 1]])
        if state is None:
            r0 = model.simulate(np.array([t[k]]), lengths[:1], acts[:1])
            f0 = r0.force[0]
            state = model.get_state()
        r = model.simulate(t[k:k + 2], lengths, acts, state=state)
        state = model.get_state()
        forces.append(r.force[-1])
    forces[0] = f0
    return np.array(forces)


@needs_cc
def test_fmu_needs_no_vm_core_and_matches_model_simulate(tmp_path, fmus):
    path, model = fmus("Brachialis", "natural-discrete")
    a = trace("Brachialis.natural-discrete.sine-length.csv")
    # a coarser table than the communication step: FMPy interpolates between rows
    sig = _signals(a, t_end=0.8)[::5]
    np.save(tmp_path / "sig.npy", sig)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([sys.executable, "-c", _SUBPROCESS, path, str(tmp_path / "sig.npy"), "0.001",
                        str(tmp_path / "out.npy")], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr + r.stdout
    res = np.load(tmp_path / "out.npy")
    assert len(res) == 801
    expected = _seen_input_run(model.copy(), sig, res)
    err = np.max(np.abs(res["force"] - expected)) / model.f0
    assert err <= 1e-9, f"FMU vs Model.simulate on the same input: {err:.3g} F0"
    assert np.ptp(res["force"]) > 0.05 * model.f0      # it did something


@needs_cc
def test_input_derivatives_move_inputs_linearly_over_a_step(fmus, tmp_path):
    """With fmi2SetRealInputDerivatives (order 1) at every 1 ms point, the FMU
    sees exactly the piecewise-linear trace: it gives Model.simulate's forces."""
    path, model = fmus("Soleus-like", "natural-continuous")
    a = trace("Soleus-like.natural-continuous.sine-length.csv")
    n = 600
    t, L, U = a["time"][:n], a["length"][:n], a["activation"][:n]
    s = Slave(fmpy.extract(path, unzipdir=str(tmp_path / "x")))
    try:
        s.start(length=L[0], activation=U[0])
        out = [s.get("force")[0]]
        vr = [s.vr["length"], s.vr["activation"]]
        for k in range(n - 1):
            h = t[k + 1] - t[k]
            s.set(length=L[k], activation=U[k])
            s.f.setRealInputDerivatives(vr, [1, 1], [(L[k + 1] - L[k]) / h, (U[k + 1] - U[k]) / h])
            s.f.doStep(t[k], h)
            out.append(s.get("force")[0])
    finally:
        s.free()
    r = model.copy().simulate(t, L, U)
    err = np.max(np.abs(np.array(out) - r.force)) / model.f0
    assert err <= 1e-9, f"{err:.3g} F0"


# ---------------------------------------------------------------------------------
# accuracy against the independent traces, step-size independence
# ---------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _trace_run(fname, step):
    mus, strat, _ = fname[:-4].split(".")
    path, model = _fmu(TRACE_MUSCLES[mus], strat)
    sig = _signals(trace(fname), fes=strat == "intramuscular-fes")
    return model.f0, _simulate(path, sig, step, outputs=("force",))


@pytest.mark.parametrize("fname", RUN_TRACES)
def test_trace_at_a_0p1_ms_communication_step(fname, fmus):
    f0, res = _trace_run(fname, 1e-4)
    a = trace(fname)
    force = np.interp(a["time"], res["time"], res["force"])
    err = np.max(np.abs(force - a["force"])) / f0
    assert err < 5e-4, f"{fname}: max |FMU - trace| = {err:.3g} F0"


RAMP_HOLD = [f for f in (TRACE_FILES if os.environ.get("VM_FMU_ALL_TRACES") else RUN_TRACES)
             if f.endswith("ramp-hold.csv")]


def _run_with_derivatives(path, a, every, fes):
    """Our master loop on FMPy's FMU2Slave: a communication step of *every*
    trace rows, each input set at the step's start with the slope to its
    end (fmi2SetRealInputDerivatives, order 1). Returns (times, forces)."""
    t, L, U, Fq = a["time"], a["length"], a["activation"], a["frequency"]
    idx = np.arange(0, len(t), every)
    s = Slave(fmpy.extract(path))
    try:
        s.start(length=L[0], activation=U[0])
        names = ["length", "activation"] + (["frequency"] if fes else [])
        cols = {"length": L, "activation": U, "frequency": Fq}
        vr = [s.vr[n] for n in names]
        out = [s.get("force")[0]]
        for i0, i1 in zip(idx[:-1], idx[1:]):
            h = t[i1] - t[i0]
            s.set(**{n: cols[n][i0] for n in names})
            s.f.setRealInputDerivatives(vr, [1] * len(vr), [(cols[n][i1] - cols[n][i0]) / h for n in names])
            s.f.doStep(t[i0], h)
            out.append(s.get("force")[0])
        assert s.messages == []
    finally:
        s.free()
    return t[idx], np.array(out)


@pytest.mark.parametrize("fname", RAMP_HOLD)
def test_communication_steps_of_0p1_1_and_5_ms_agree(fname, fmus):
    """Step-size independence. A master that gives the input derivatives
    (canInterpolateInputs) at 1 and 5 ms against FMPy's 0.1 ms run; FMPy's
    own loop (no derivatives: SPEC 8's extrapolation) at 1 ms too. (At 5 ms
    the extrapolation sees each kink of the activation one step late: up to
    2e-3 F0 on the 0.1 s ramp down of these traces, an input effect, not
    the FMU's.)"""
    mus, strat, _ = fname[:-4].split(".")
    path, model = _fmu(TRACE_MUSCLES[mus], strat)
    a = trace(fname)
    f0, fine = _trace_run(fname, 1e-4)
    grid = np.arange(0.0, 2.0 + 1e-9, 5e-3)
    ref = np.interp(grid, fine["time"], fine["force"])
    runs = {"1 ms, derivatives": _run_with_derivatives(path, a, 1, strat == "intramuscular-fes"),
            "5 ms, derivatives": _run_with_derivatives(path, a, 5, strat == "intramuscular-fes")}
    r1 = _trace_run(fname, 1e-3)[1]
    runs["1 ms, FMPy"] = (r1["time"], r1["force"])
    for label, (t, f) in runs.items():
        err = np.max(np.abs(np.interp(grid, t, f) - ref)) / f0
        assert err < 1e-3, f"{fname}: {label} vs 0.1 ms: {err:.3g} F0"


# ---------------------------------------------------------------------------------
# FMU state, instances, bad input
# ---------------------------------------------------------------------------------
def _drive(s, t0, n, h=1e-3, L0=0.145):
    out = []
    for k in range(n):
        t = t0 + k * h
        s.set(length=L0 + 0.01 * np.sin(9 * t), activation=min(1.0, 3 * t))
        s.f.doStep(t, h)
        out.append(s.get("force", "fascicle_length", "fascicle_velocity"))
    return np.array(out)


@needs_cc
def test_fmu_state_continues_bit_for_bit(fmus, tmp_path):
    path, _ = fmus("Song App E", "natural-discrete-bc")
    d = fmpy.extract(path, unzipdir=str(tmp_path / "x"))
    s = Slave(d)
    try:
        s.start(length=0.17)
        _drive(s, 0.0, 150, L0=0.17)
        st = s.f.getFMUstate()
        a = _drive(s, 0.15, 120, L0=0.17)
        s.f.setFMUstate(st)
        b = _drive(s, 0.15, 120, L0=0.17)
        assert np.array_equal(a, b)
        blob = s.f.serializeFMUstate(st)
        s.f.freeFMUstate(st)
        other = Slave(d, "second")
        try:
            other.start(length=0.15)
            st2 = other.f.deSerializeFMUstate(blob)
            other.f.setFMUstate(st2)
            c = _drive(other, 0.15, 120, L0=0.17)
            other.f.freeFMUstate(st2)
        finally:
            other.free()
        assert np.array_equal(a, c)
    finally:
        s.free()


@needs_cc
def test_two_instances_in_one_process_are_independent(fmus, tmp_path):
    path, _ = fmus("Song App E", "natural-discrete-bc")
    d = fmpy.extract(path, unzipdir=str(tmp_path / "x"))
    solo = Slave(d, "solo")
    try:
        solo.start(length=0.17)
        alone = _drive(solo, 0.0, 200, L0=0.17)
    finally:
        solo.free()
    again = Slave(d, "again")     # fmi2Reset gives a fresh run
    try:
        again.start(length=0.17)
        _drive(again, 0.0, 50, L0=0.17)
        again.f.terminate()
        again.f.reset()
        again.start(length=0.17)
        assert np.array_equal(_drive(again, 0.0, 200, L0=0.17), alone)
    finally:
        again.free()
    a, b = Slave(d, "a"), Slave(d, "b")
    try:
        a.start(length=0.17)
        b.start(length=0.175)
        ra, rb = [], []
        for k in range(200):     # interleaved, different inputs
            t = k * 1e-3
            ra.append(_drive(a, t, 1, L0=0.17)[0])
            b.set(length=0.175, activation=0.2)
            b.f.doStep(t, 1e-3)
            rb.append(b.get("force")[0])
        assert np.array_equal(np.array(ra), alone)
        assert rb[-1] != ra[-1][0]
    finally:
        a.free()
        b.free()


@needs_cc
def test_bad_inputs_give_fmi2error_with_a_logged_message(fmus, tmp_path):
    path, _ = fmus("Brachialis", "intramuscular-fes")
    s = Slave(fmpy.extract(path, unzipdir=str(tmp_path / "x")))
    try:
        s.start(length=0.145)
        s.set(frequency=20.0, activation=0.5)
        s.f.doStep(0.0, 1e-3)
        before = s.get("force", "fascicle_length")
        cases = [
            (lambda: s.set(length=float("nan")), "length = nan"),
            (lambda: s.set(length=0.0), "length = 0"),
            (lambda: s.set(length=-0.1), "length = -0.1"),
            (lambda: s.set(activation=float("nan")), "activation = nan"),
            (lambda: s.set(frequency=-1.0), "frequency = -1"),
            (lambda: s.f.doStep(1e-3, float("nan")), "communication step nan"),
            (lambda: s.f.doStep(1e-3, -1e-3), "communication step -0.001"),
            (lambda: s.f.doStep(1e-3, 0.0), "communication step 0"),
            (lambda: s.f.doStep(1e-3, 10.5), "over the limit of 10 s"),
            (lambda: s.f.doStep(1e-3, 1e-13), "below the floor of 1e-12 s"),
            (lambda: s.f.doStep(0.5, 1e-3), "not the FMU's time"),
        ]
        for call, text in cases:
            s.messages.clear()
            with pytest.raises(Exception, match="status 3"):
                call()
            assert len(s.messages) == 1 and s.messages[0][0] == 3, text
            assert text in s.messages[0][1], s.messages[0][1]
        # nothing was taken: the run continues from where it was
        assert s.get("force", "fascicle_length") == before
        s.f.doStep(1e-3, 1e-3)
        assert np.isfinite(s.get("force")[0])
    finally:
        s.free()


@needs_cc
def test_wrong_guid_and_model_exchange_are_refused(fmus, tmp_path):
    path, _ = fmus("Brachialis", "natural-discrete")
    d = fmpy.extract(path, unzipdir=str(tmp_path / "x"))
    md = read_model_description(d)
    f = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    with pytest.raises(Exception, match="instantiate"):
        f.instantiate()
    f.freeLibrary()


# ---------------------------------------------------------------------------------
# command line and rebuild
# ---------------------------------------------------------------------------------
def test_cli_refuses_several_muscles_for_an_fmu(tmp_path, capsys):
    db = tmp_path / "m.mat"
    sample_db().save(db)
    code = cli_main(["export", str(db), "--muscle", "Brachialis", "--muscle", "Soleus-like",
                     "-o", str(tmp_path / "two.fmu")])
    err = capsys.readouterr().err
    assert code == 1 and "an FMU holds one muscle" in err and "Traceback" not in err
    assert not (tmp_path / "two.fmu").exists()


def test_simulate_points_an_fmu_to_fmi_tools(tmp_path, capsys):
    path = tmp_path / "b.fmu"
    F.export_fmu(sample_db(), "Brachialis", path, compiler=None)
    (tmp_path / "in.csv").write_text("time,length,activation\n0,0.145,0\n0.001,0.145,0\n")
    code = cli_main(["simulate", str(path), "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                     "--output", str(tmp_path / "out.csv")])
    err = capsys.readouterr().err
    assert code == 1 and "an FMU runs in FMI tools" in err and not (tmp_path / "out.csv").exists()


def test_rebuild_regenerates_the_fmu_from_the_current_database(tmp_path):
    mdb = sample_db()
    path = tmp_path / "b.fmu"
    first = F.export_fmu(mdb, "Brachialis", path, compiler=None)
    import copy
    changed = copy.deepcopy(mdb)
    changed["Brachialis"].mass = mdb["Brachialis"].mass * 2
    rep = F.rebuild_fmu(path, changed, compiler=None)
    assert rep["rebuilt"] == ["Brachialis"] and rep["kept"] == []
    md = read_model_description(str(path))
    assert md.guid == rep["export"].guid != first.guid
    assert F.fmu_muscle_name(path) == "Brachialis"
    with zipfile.ZipFile(path) as z:
        data = z.read("sources/model_data.c").decode()
    assert repr(float(mdb["Brachialis"].mass * 2)) in data
    # a database without that muscle leaves the FMU as it is
    renamed = copy.deepcopy(mdb)
    renamed["Brachialis"].name = "Renamed"
    before = path.read_bytes()
    rep = F.rebuild_fmu(path, renamed, compiler=None)
    assert rep == {"rebuilt": [], "kept": ["Brachialis"], "export": None}
    assert path.read_bytes() == before


@needs_cc
def test_any_muscle_name_gives_valid_c_and_xml(tmp_path):
    import copy
    mdb = copy.deepcopy(sample_db())
    odd = 'Ä "quoted" \\ name?/*%s*/ <&>'
    mdb["Brachialis"].name = odd
    path = tmp_path / "odd.fmu"
    res = F.export_fmu(mdb, odd, path, compiler=None)
    assert res.identifier == "vm_" + "___quoted____name____s______"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.modelName == odd and md.coSimulation.modelIdentifier == res.identifier
    folder = tmp_path / "x"
    with zipfile.ZipFile(path) as z:
        z.extractall(folder)
    cc = F.find_compiler()
    r = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-Isources",
                        "sources/model_data.c"], cwd=folder, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert F.fmu_muscle_name(path) == odd


def test_export_models_and_rebuild_models_take_an_fmu_path(tmp_path, monkeypatch):
    from vm_core.model import ModelError, export_models, rebuild_models
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-cc"))
    mdb = sample_db()
    path = tmp_path / "b.fmu"
    notes = export_models(mdb, ["Brachialis"], path)
    assert zipfile.is_zipfile(path) and F.fmu_muscle_name(path) == "Brachialis"
    assert any("source FMU" in n and "-lm" in n for n in notes)
    assert rebuild_models(path, mdb)["rebuilt"] == ["Brachialis"]
    with pytest.raises(ModelError, match="one muscle"):
        export_models(mdb, ["Brachialis", "Soleus-like"], tmp_path / "two.fmu")
    assert not (tmp_path / "two.fmu").exists()
