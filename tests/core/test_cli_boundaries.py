"""The command line at its boundaries (SPEC 8): every subcommand over a
corpus of bad files exits 1 with one line on stderr naming the file, never a
traceback; usage errors exit 2; good-but-odd inputs work."""
import copy
import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from vm_core import shipped
from vm_core.cli import main

SAMPLE = json.loads(Path(shipped.path(shipped.SAMPLE_MUSCLES)).read_text(encoding="utf-8"))
HUMAN = json.loads(Path(shipped.path(shipped.HUMAN)).read_text(encoding="utf-8"))


def _muscles(tmp, mutate=None, name="m.json", ft="human_fiber_types.json"):
    d = copy.deepcopy(SAMPLE)
    d["fiber_type_database"] = ft
    if mutate:
        mutate(d)
    p = tmp / name
    p.write_text(json.dumps(d, allow_nan=True), encoding="utf-8")
    return p


def _fiber(tmp, mutate, name):
    d = copy.deepcopy(HUMAN)
    mutate(d)
    p = tmp / name
    p.write_text(json.dumps(d, allow_nan=True), encoding="utf-8")
    return p


def _model_doc(tmp):
    """A valid exported model document of Brachialis (as a dict)."""
    p = tmp / "good_model.json"
    if not p.exists():
        assert main(["export", str(tmp / "good.json"), "--muscle", "Brachialis", "-o", str(p)]) == 0
    return json.loads(p.read_text(encoding="utf-8"))


def _model(tmp, name, mutate):
    d = copy.deepcopy(_model_doc(tmp))
    mutate(d)
    p = tmp / name
    p.write_text(json.dumps(d, allow_nan=True), encoding="utf-8")
    return p


def _set_alloc(key, value):
    def f(d):
        d["muscles"][0]["fiber_types"]["S"][key] = value
    return f


def _set_muscle(key, value):
    def f(d):
        if value is KeyError:
            del d["muscles"][0][key]
        else:
            d["muscles"][0][key] = value
    return f


def _set_type(key, value):
    def f(d):
        d["muscles"][0]["types"][0][key] = value
    return f


def _set_model_muscle(key, value):
    def f(d):
        if value is KeyError:
            del d["muscles"][0]["muscle"][key]
        else:
            d["muscles"][0]["muscle"][key] = value
    return f


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("corpus")
    shutil.copy(shipped.path(shipped.HUMAN), tmp / "human_fiber_types.json")
    _muscles(tmp, name="good.json")
    bad = {}
    bad["empty.json"] = tmp / "empty.json"
    bad["empty.json"].write_bytes(b"")
    (tmp / "junk.mat").write_bytes(b"\x00\x01junk" * 50)
    bad["junk.mat"] = tmp / "junk.mat"
    (tmp / "trunc.json").write_text(json.dumps(SAMPLE)[:300])
    bad["trunc.json"] = tmp / "trunc.json"
    (tmp / "deep.json").write_text('{"format": "virtual-muscle/muscles", "x": ' + "[" * 100000 + "]" * 100000 + "}")
    bad["deep.json"] = tmp / "deep.json"
    bad["muscles5.json"] = _muscles(tmp, lambda d: d.update(muscles=[5]), "muscles5.json")
    bad["muscles_obj.json"] = _muscles(tmp, lambda d: d.update(muscles={"a": 1}), "muscles_obj.json")
    for tag, v in (("1e7", 1e7), ("1e9", 10**9), ("inf", math.inf), ("2.7", 2.7), ("-3", -3), ("big", 10**400),
                   ("text", "3")):
        bad[f"n_units_{tag}.json"] = _muscles(tmp, _set_alloc("n_units", v), f"n_units_{tag}.json")
    bad["units_len.json"] = _muscles(tmp, _set_alloc("units", [0.2, 0.2, 0.2]), "units_len.json")
    bad["mass_big.json"] = _muscles(tmp, _set_muscle("mass", 10**400), "mass_big.json")
    bad["no_ur.json"] = _muscles(tmp, _set_muscle("Ur", KeyError), "no_ur.json")
    bad["self.json"] = _muscles(tmp, lambda d: d.update(fiber_type_database="self.json"), "self.json")
    bad["a.json"] = _muscles(tmp, lambda d: d.update(fiber_type_database="b.json"), "a.json")
    _muscles(tmp, lambda d: d.update(fiber_type_database="a.json"), "b.json")
    bad["version2.json"] = _muscles(tmp, lambda d: d.update(version=2), "version2.json")
    bad["version_text.json"] = _muscles(tmp, lambda d: d.update(version="one"), "version_text.json")
    bad["too_many.json"] = _fiber(tmp, lambda d: d.update(fiber_types=d["fiber_types"] * 40), "too_many.json")
    bad["ft_bad.json"] = _fiber(tmp, lambda d: d["fiber_types"][0].update(Tf1=[1]), "ft_bad.json")
    big = tmp / "big.json"
    with open(big, "wb") as f:
        f.truncate(101 * 1000 * 1000)            # sparse: over the 100 MB limit without writing it
    bad["big.json"] = big
    os.mkfifo(tmp / "fifo.json")
    bad["fifo.json"] = tmp / "fifo.json"
    bad["dir.json"] = tmp / "dir.json"
    (tmp / "dir.json").mkdir()
    if os.path.exists("/dev/zero"):
        bad["/dev/zero"] = "/dev/zero"
    import scipy.io as sio
    sio.savemat(tmp / "wrongclass.mat", {"Fiber_Type_Database": np.ones((1, 3)),
                                          "FTD_General_Parameters": np.ones((1, 1))})
    bad["wrongclass.mat"] = tmp / "wrongclass.mat"
    # model files
    for tag, f in (("mass-140", _set_model_muscle("mass", -140.0)), ("mass0", _set_model_muscle("mass", 0.0)),
                   ("L0zero", _set_model_muscle("L0", 0.0)), ("L0Tzero", _set_model_muscle("L0T", 0.0)),
                   ("no_ur", _set_model_muscle("Ur", KeyError)), ("tf3", _set_type("Tf3", 0.0)),
                   ("vmax", _set_type("Vmax", 1.0)), ("nan_tf1", _set_type("Tf1", math.nan)),
                   ("af0", _set_type("af", 0.0)), ("k1", lambda d: d["muscles"][0]["general"].update(k1=1e-300)),
                   ("no_types", lambda d: d["muscles"][0].update(types=[])),
                   ("muscles5", lambda d: d.update(muscles=[5])),
                   ("unit_index", lambda d: d["muscles"][0]["units"].update(type=[7] * 5)),
                   ("units_huge", lambda d: d["muscles"][0]["units"].update(pcsa=[0.1] * 10**5)),
                   ("version_new", lambda d: d.update(version=9))):
        bad[f"model_{tag}.json"] = _model(tmp, f"model_{tag}.json", f)
    (tmp / "in.csv").write_text("time,length,activation,frequency\n0,0.145,0,0\n0.001,0.145,0.1,10\n"
                                "0.002,0.145,0.2,10\n")
    return tmp, bad


COMMANDS = {
    "info": lambda p, tmp: ["info", p],
    "convert": lambda p, tmp: ["convert", p, str(tmp / "out.json")],
    "simulate": lambda p, tmp: ["simulate", p, "--muscle", "Brachialis", "--input", str(tmp / "in.csv"),
                                "--output", str(tmp / "out.csv")],
    "export": lambda p, tmp: ["export", p, "--muscle", "Brachialis", "-o", str(tmp / "out_model.json")],
    "plot": lambda p, tmp: ["plot", p, "--muscle", "Brachialis", "--protocol", "twitch", "-o", str(tmp / "p.csv")],
}


def _one_line_error(capsys, argv, name):
    code = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 1, (argv, code, err)
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in err
    assert name in lines[0] or os.path.basename(name) in lines[0], (name, lines[0])
    return lines[0]


def test_every_subcommand_refuses_every_bad_file_in_one_line(corpus, capsys):
    tmp, bad = corpus
    model_only = {k for k in bad if k.startswith("model_")}
    for key, path in bad.items():
        for cmd, argv in COMMANDS.items():
            if key in model_only and cmd in ("convert", "export", "info"):
                continue        # a model file is not a database: refused by those too (tested below)
            _one_line_error(capsys, argv(str(path), tmp), str(path))


@pytest.mark.parametrize("key,needle", [
    ("n_units_1e7.json", "at most 1000 units"), ("n_units_inf.json", "units of S"),
    ("n_units_2.7.json", "whole number"), ("n_units_-3.json", "whole number"),
    ("units_len.json", "must hold n_units = 2"),
    ("self.json", "not a fiber-type database"), ("a.json", "not a fiber-type database"),
    ("deep.json", "nested too deeply"), ("muscles5.json", "fields"), ("fifo.json", "not a regular file"),
    ("big.json", "100 MB"), ("wrongclass.mat", "struct"), ("too_many.json", "at most 100 fiber types"),
    ("model_mass-140.json", "mass"), ("model_tf3.json", "Tf3"), ("model_vmax.json", "Vmax"),
    ("model_nan_tf1.json", "Tf1"), ("model_no_ur.json", "Ur is missing"), ("model_no_types.json", "types"),
    ("model_L0Tzero.json", "L0T"), ("model_muscles5.json", "must be an object"),
    ("model_units_huge.json", "at most 1000"), ("no_ur.json", "Ur = None refused: is missing"),
    ("model_k1.json", "k1")])
def test_messages_name_the_field(corpus, capsys, key, needle):
    tmp, bad = corpus
    argv = COMMANDS["info" if key in ("wrongclass.mat", "too_many.json") else "simulate"](str(bad[key]), tmp)
    line = _one_line_error(capsys, argv, str(bad[key]))
    assert needle in line


def test_model_files_are_refused_as_databases(corpus, capsys):
    tmp, bad = corpus
    for cmd in ("info", "convert", "export"):
        line = _one_line_error(capsys, COMMANDS[cmd](str(bad["model_tf3.json"]), tmp), str(bad["model_tf3.json"]))
        assert "model" in line


def test_usage_errors_exit_2(corpus, capsys):
    tmp, _bad = corpus
    for argv in (["simulate", str(tmp / "good.json")], ["export"], ["bogus"],
                 ["simulate", str(tmp / "good.json"), "--muscle", "B", "--input", "x", "--output", "y",
                  "--smooth-length", "abc"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
    capsys.readouterr()


@pytest.mark.parametrize("ext", [".mat", ".csv", ".txt", ""])
def test_export_refuses_other_extensions_and_writes_nothing(corpus, capsys, ext):
    tmp, _bad = corpus
    out = tmp / f"model_out{ext}"
    line = _one_line_error(capsys, ["export", str(tmp / "good.json"), "--muscle", "Brachialis", "-o", str(out)],
                           str(out))
    assert ".json" in line and ".fmu" in line and not out.exists()


def test_fmu_export_takes_one_muscle(corpus, capsys):
    tmp, _bad = corpus
    line = _one_line_error(capsys, ["export", str(tmp / "good.json"), "--muscle", "Brachialis", "--muscle", "Soleus",
                                    "-o", str(tmp / "x.fmu")], "x.fmu")
    assert "one muscle" in line


@pytest.mark.parametrize("rows,needle", [
    ("0,0.145,0\n1e300,0.145,0\n", "at most 10 s"), ("0,0.145,0\n1_5,0.145,0\n", "'1_5'"),
    ("0,0.145,0\n0.001,-0.1,0\n", "length must be > 0"), ("0,0.145,0\n0,0.145,0\n", "strictly increasing"),
    ("0,0.145,0\n0.001,nan,0\n", "not finite"), ("0,0.145,0\n0.001,0.145\n", "not a number")])
def test_bad_input_csv_one_line(corpus, capsys, rows, needle):
    tmp, _bad = corpus
    p = tmp / "bad_in.csv"
    p.write_text("time,length,activation\n" + rows)
    line = _one_line_error(capsys, COMMANDS["simulate"](str(tmp / "good.json"), tmp)[:4] +
                           ["--input", str(p), "--output", str(tmp / "o.csv")], str(p))
    assert needle in line


def test_csv_with_byte_order_mark_is_read(corpus, capsys):
    tmp, _bad = corpus
    p = tmp / "bom.csv"
    p.write_bytes("\ufefftime,length,activation\n0,0.145,0\n0.001,0.145,0.5\n".encode("utf-8"))
    assert main(["simulate", str(tmp / "good.json"), "--muscle", "Brachialis", "--input", str(p),
                 "--output", str(tmp / "bom_out.csv")]) == 0
    assert (tmp / "bom_out.csv").read_text().count("\n") == 3


def test_version_given_as_text_reads(corpus, capsys):
    tmp, _bad = corpus
    p = _muscles(tmp, lambda d: d.update(version="1"), "v1.json")
    assert main(["info", str(p)]) == 0
    assert "Brachialis" in capsys.readouterr().out


def test_convert_to_mat_writes_the_fiber_types_beside_and_says_so(corpus, capsys, tmp_path):
    tmp, _bad = corpus
    out = tmp_path / "m.mat"
    assert main(["convert", str(tmp / "good.json"), str(out)]) == 0
    assert str(tmp_path / "human_fiber_types.mat") in capsys.readouterr().out
    shutil.copy(shipped.path(shipped.FELINE), tmp_path / "feline.json")
    assert main(["convert", str(tmp_path / "feline.json"), str(tmp_path / "other.mat")]) == 0
    os.replace(tmp_path / "other.mat", tmp_path / "human_fiber_types.mat")     # a different file of that name
    before = (tmp_path / "human_fiber_types.mat").read_bytes()
    line = _one_line_error(capsys, ["convert", str(tmp / "good.json"), str(out)], "human_fiber_types.mat")
    assert "not replaced" in line and (tmp_path / "human_fiber_types.mat").read_bytes() == before


def test_huge_geometric_increase_is_a_validation_error_and_a_load_note(corpus, capsys):
    import vm_core
    from vm_core.errors import ValidationError
    tmp, _bad = corpus
    p = _muscles(tmp, _set_alloc("method", "1e300-geometric"), "geometric.json")
    assert main(["info", str(p)]) == 0        # stored units win; the rule that cannot apply is reported
    assert "'1e+300-geometric' rule (kept as stored)" in capsys.readouterr().out
    mdb = vm_core.load(p)
    with pytest.raises(ValidationError, match="fractional increase"):
        mdb.apply_method([0], ["F"], "geometric", 1e300)       # 3 units: (1 + g)^2 overflows
    assert mdb[0].alloc["F"].method == "default"


@pytest.mark.parametrize("name", ["m.mat", "m.csv", "m"])
def test_export_api_refuses_other_extensions(tmp_path, name):
    import vm_core
    from vm_core.model import ModelError
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    with pytest.raises(ModelError, match=r"\.json model file or a \.fmu"):
        vm_core.export_models(mdb, ["Brachialis"], tmp_path / name)
    assert not (tmp_path / name).exists()
