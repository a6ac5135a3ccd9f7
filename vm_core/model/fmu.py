"""FMI 2.0 co-simulation FMU export (SPEC 8, ``export ... -o NAME.fmu``).

An FMU is a zip archive::

    modelDescription.xml            FMI 2.0, CoSimulation, variables, units
    sources/                        the kernel's C files (the same ones the
                                    Python extension compiles), the FMI
                                    wrapper and model_data.c (the muscle)
    binaries/linux64/<id>.so        compiled at export when a C compiler is found
    resources/model.json            the embedded model as a model file (for
                                    reading and for "Rebuild existing model";
                                    the binary does not read it)

The muscle's constants go into ``model_data.c`` at full precision, so the
FMU needs neither the databases nor Python.  Without a C compiler the export
is a source FMU, and :attr:`FmuExport.message` gives the one command that
builds its binary.
"""
from __future__ import annotations

import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..errors import FileFormatError
from ..io.atomic import atomic_path
from .spec import STRATEGIES, STRATEGY_LABELS, ModelError, ModelSpec, from_database

FMU_FORMAT = 1          # changes whenever the wrapper's behaviour does (it enters the guid)
DEFAULT_HMAX = 1e-3     # internal step limit, s (the Python model's default)
MODEL_RESOURCE = "resources/model.json"
_GUID_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "virtual-muscle/fmu")

# value references: the same table as the enum of fmu_csrc/vm_fmi2.c
VR = {"length": 0, "activation": 1, "frequency": 2, "force": 3, "activation_out": 4,
      "force_f0": 5, "fascicle_length": 6, "fascicle_velocity": 7, "mass": 8, "L0": 9,
      "L0T": 10, "Lpath": 11, "F0": 12, "Lmax": 13}
OUTPUT_VARIABLES = {"activation": "activation_out", "force_f0": "force_f0",
                    "fascicle_length": "fascicle_length", "fascicle_velocity": "fascicle_velocity"}
_OUTPUT_BITS = {"activation": 1, "force_f0": 2, "fascicle_length": 4, "fascicle_velocity": 8}

_WRAPPER_FILES = ("vm_fmi2.h", "vm_fmu_model.h", "vm_fmu_kernel.h", "vm_fmi2.c", "vm_fmu_kernel.c")


# ---------------------------------------------------------------------------------
# names
# ---------------------------------------------------------------------------------
def model_identifier(name: str) -> str:
    """SPEC 8: every character other than ASCII letters, digits and ``_``
    becomes ``_``; prefixed ``vm_`` unless it starts with a letter."""
    ident = "".join(c if (c.isascii() and (c.isalnum() or c == "_")) else "_" for c in str(name))
    if not (ident[:1].isascii() and ident[:1].isalpha()):
        ident = "vm_" + ident
    return ident


def _model_document(spec: ModelSpec, source: dict | None = None) -> dict:
    from .export import MODEL_FORMAT, VERSION
    d = spec.to_dict()
    return {"format": MODEL_FORMAT, "version": VERSION, "source": source or {}, "muscles": [d]}


def model_guid(spec: ModelSpec) -> str:
    """A UUID derived from the embedded model: the same model (and FMU format)
    gives the same guid, any other constant another one."""
    d = spec.to_dict()
    canon = json.dumps({"fmu_format": FMU_FORMAT, "hmax": DEFAULT_HMAX, "model": d},
                       sort_keys=True, allow_nan=False, separators=(",", ":"))
    return "{" + str(uuid.uuid5(_GUID_NAMESPACE, canon)) + "}"


# ---------------------------------------------------------------------------------
# the C sources
# ---------------------------------------------------------------------------------
def _package_dir(sub: str):
    return resources.files("vm_core.model").joinpath(sub)


def kernel_source_files() -> dict:
    """The kernel's C files as installed with the package ({name: text}):
    every .c and .h of ``vm_core/model/csrc`` except the CPython binding."""
    out = {}
    d = _package_dir("csrc")
    if not d.is_dir():
        raise ModelError("the C kernel sources (vm_core/model/csrc) are not installed with this "
                         "package; reinstall it")
    for entry in sorted(d.iterdir(), key=lambda e: e.name):
        if entry.name.endswith((".c", ".h")):
            text = entry.read_text(encoding="utf-8")
            if "Python.h" in text:
                continue         # the binding, not the kernel
            out[entry.name] = text
    if not any(n.endswith(".c") for n in out):
        raise ModelError("no C kernel source found in vm_core/model/csrc")
    return out


def wrapper_source_files() -> dict:
    d = _package_dir("fmu_csrc")
    out = {}
    for n in _WRAPPER_FILES:
        f = d.joinpath(n)
        if not f.is_file():
            raise ModelError(f"the FMU wrapper source {n} is not installed with this package")
        out[n] = f.read_text(encoding="utf-8")
    return out


def _c_string(s: str) -> str:
    out = []
    for b in str(s).encode("utf-8"):
        ch = chr(b)
        if ch in '"\\?':
            out.append("\\" + ch)
        elif 32 <= b < 127:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def _c_doubles(values, per_line=4) -> str:
    vals = [float(v) for v in values]
    for v in vals:
        if not math.isfinite(v):
            raise ModelError(f"the model holds a non-finite constant ({v!r}); it cannot be exported")
    if not vals:
        return "0.0"
    items = [repr(v) for v in vals]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n    ".join(lines)


def model_data_c(spec: ModelSpec, guid: str, ident: str) -> str:
    """The generated C source holding the muscle (vm_fmu_model_data)."""
    G, TP, UT, UP, UTHR = spec.arrays()
    pcsa, f0, lmax = spec.derived()
    m = spec.muscle
    outputs = sum(_OUTPUT_BITS[o] for o in spec.outputs if o in _OUTPUT_BITS)
    nt, ntp = TP.shape
    nu = len(UT)
    ut = ", ".join(str(int(i)) for i in UT) or "0"
    return f"""/* Generated by virtual-muscle: the muscle {ident} ({STRATEGY_LABELS[spec.strategy]}).
 * Every constant at full precision; the arrays are those of ModelSpec.arrays(). */
#include "vm_fmu_model.h"

static const double G_[{len(G)}] = {{
    {_c_doubles(G)}
}};
static const double TP_[{nt * ntp}] = {{
    {_c_doubles(TP.ravel())}
}};
static const int UT_[{max(nu, 1)}] = {{ {ut} }};
static const double UP_[{max(nu, 1)}] = {{
    {_c_doubles(UP)}
}};
static const double UTHR_[{max(nu, 1)}] = {{
    {_c_doubles(UTHR)}
}};

const vm_fmu_model vm_fmu_model_data = {{
    {_c_string(spec.name)},
    {_c_string(ident)},
    {_c_string(guid)},
    {STRATEGIES.index(spec.strategy)},   /* {spec.strategy} */
    {outputs},   /* additional outputs: {', '.join(spec.outputs) or 'none'} */
    {nt}, {nu},
    {len(G)}, {ntp},
    G_, TP_, UT_, UP_, UTHR_,
    {DEFAULT_HMAX!r},
    {float(m['mass'])!r}, {float(m['L0'])!r}, {float(m['L0T'])!r}, {float(m['Lpath'])!r},
    {float(f0)!r}, {float(lmax)!r}
}};
"""


# ---------------------------------------------------------------------------------
# modelDescription.xml
# ---------------------------------------------------------------------------------
def _units(f0: float, L0_cm: float) -> dict:
    """name -> BaseUnit attributes (SI exponents and factor)."""
    return {
        "m": {"m": "1"},
        "1": {},
        "pps": {"s": "-1"},
        "N": {"kg": "1", "m": "1", "s": "-2"},
        "F0": {"kg": "1", "m": "1", "s": "-2", "factor": repr(float(f0))},
        "L0": {"m": "1", "factor": repr(L0_cm / 100.0)},
        "L0/s": {"m": "1", "s": "-1", "factor": repr(L0_cm / 100.0)},
        "g": {"kg": "1", "factor": "0.001"},
        "cm": {"m": "1", "factor": "0.01"},
    }


def _variables(spec: ModelSpec):
    """(name, vr, causality, variability, unit, start or None, description, deps)."""
    m = spec.muscle
    pcsa, f0, lmax = spec.derived()
    fes = spec.strategy == "intramuscular-fes"
    v = [("length", "input", "continuous", "m", (m["L0"] + m["L0T"]) / 100.0,
          "musculotendon length", None),
         ("activation", "input", "continuous", "1", 0.0,
          "activation (clipped to [0, 1])" if not fes else
          "fraction of the PCSA recruited (clipped to [0, 1])", None)]
    if fes:
        v.append(("frequency", "input", "continuous", "pps", 0.0, "stimulus frequency", None))
    v.append(("force", "output", "continuous", "N", None, "musculotendon force", ["length"]))
    for o in ("activation", "force_f0", "fascicle_length", "fascicle_velocity"):
        if o in spec.outputs:
            name = OUTPUT_VARIABLES[o]
            unit, desc, deps = {
                "activation": ("1", "activation after clipping", ["activation"]),
                "force_f0": ("F0", "musculotendon force in units of F0", ["length"]),
                "fascicle_length": ("L0", "fascicle (CE) length", []),
                "fascicle_velocity": ("L0/s", "fascicle velocity (negative = shortening)", []),
            }[o]
            v.append((name, "output", "continuous", unit, None, desc, deps))
    for name, unit, val, desc in (("mass", "g", m["mass"], "wet mass of the belly"),
                                  ("L0", "cm", m["L0"], "optimal fascicle length"),
                                  ("L0T", "cm", m["L0T"], "tendon + aponeurosis length at F0"),
                                  ("Lpath", "cm", m["Lpath"], "maximum musculotendon length"),
                                  ("F0", "N", f0, "maximal isometric force"),
                                  ("Lmax", "L0", lmax, "fascicle length at maximal path length")):
        v.append((name, "calculatedParameter", "fixed", unit, float(val), desc, []))
    return [(n, VR[n], c, var, u, s, d, deps) for (n, c, var, u, s, d, deps) in v]


def model_description_xml(spec: ModelSpec, guid: str, ident: str, source_files) -> bytes:
    from .. import __version__
    pcsa, f0, lmax = spec.derived()
    variables = _variables(spec)
    index = {v[0]: i + 1 for i, v in enumerate(variables)}
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": spec.name, "guid": guid,
        "description": f"Virtual Muscle model of {spec.name}: {STRATEGY_LABELS[spec.strategy]}, "
                       f"{spec.n_units} unit{'s' if spec.n_units != 1 else ''}, F0 {f0:.6g} N",
        "generationTool": f"virtual-muscle {__version__}",
        "variableNamingConvention": "flat", "numberOfEventIndicators": "0"})
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": ident, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "true",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false"})
    sf = ET.SubElement(cs, "SourceFiles")
    for n in source_files:
        if n.endswith(".c"):
            ET.SubElement(sf, "File", {"name": n})
    units = _units(f0, spec.muscle["L0"])
    used = []
    for v in variables:
        if v[4] not in used:
            used.append(v[4])
    ud = ET.SubElement(root, "UnitDefinitions")
    for u in used:
        ue = ET.SubElement(ud, "Unit", {"name": u})
        ET.SubElement(ue, "BaseUnit", units[u])
    lc = ET.SubElement(root, "LogCategories")
    ET.SubElement(lc, "Category", {"name": "logStatusError",
                                   "description": "refused calls and inputs (always logged)"})
    ET.SubElement(lc, "Category", {"name": "logAll", "description": "instantiation and initialisation"})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0", "stopTime": "2",
                                              "stepSize": repr(DEFAULT_HMAX)})
    mv = ET.SubElement(root, "ModelVariables")
    for (name, vr, caus, var, unit, start, desc, deps) in variables:
        attrs = {"name": name, "valueReference": str(vr), "description": desc,
                 "causality": caus, "variability": var}
        if caus in ("output", "calculatedParameter"):
            attrs["initial"] = "calculated"
        sv = ET.SubElement(mv, "ScalarVariable", attrs)
        ra = {"unit": unit}
        if caus == "input":
            ra["start"] = repr(float(start))
        ET.SubElement(sv, "Real", ra)
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    init = ET.SubElement(ms, "InitialUnknowns")
    for (name, vr, caus, var, unit, start, desc, deps) in variables:
        if caus == "output":
            ET.SubElement(outs, "Unknown", {"index": str(index[name]),
                                            "dependencies": " ".join(str(index[d]) for d in deps)})
            ideps = deps if name != "fascicle_length" else ["length"]
            ET.SubElement(init, "Unknown", {"index": str(index[name]),
                                            "dependencies": " ".join(str(index[d]) for d in ideps)})
    for (name, vr, caus, var, unit, start, desc, deps) in variables:
        if caus == "calculatedParameter":
            ET.SubElement(init, "Unknown", {"index": str(index[name]), "dependencies": ""})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


# ---------------------------------------------------------------------------------
# compiling
# ---------------------------------------------------------------------------------
def platform_tag() -> str | None:
    """The FMI 2.0 binaries folder of this machine (linux64, darwin64, win64)."""
    bits = 64 if sys.maxsize > 2 ** 32 else 32
    if sys.platform.startswith("linux"):
        return f"linux{bits}"
    if sys.platform == "darwin":
        return "darwin64"
    if sys.platform.startswith("win"):
        return f"win{bits}"
    return None


def _shared_suffix(tag: str) -> str:
    return {"linux": ".so", "darwi": ".dylib", "win64": ".dll", "win32": ".dll"}[tag[:5]]


def find_compiler() -> str | None:
    """The C compiler, found as setuptools does: sysconfig's CC (``$CC`` wins
    when set), then cc, gcc and clang on PATH.  None when there is none."""
    candidates = []
    env = os.environ.get("CC")
    if env is not None:
        candidates.append(env)
    cfg = sysconfig.get_config_var("CC")
    if cfg:
        candidates.append(cfg)
    candidates += ["cc", "gcc", "clang"]
    for c in candidates:
        try:
            words = shlex.split(c)
        except ValueError:
            continue
        if words and shutil.which(words[0]):
            return words[0]
    return None


def compile_command(ident: str, source_files, compiler: str = "cc", tag: str | None = None) -> list:
    """The command, run inside the extracted FMU, that builds its binary."""
    tag = tag or platform_tag() or "linux64"
    out = f"binaries/{tag}/{ident}{_shared_suffix(tag)}"
    shared = ["-dynamiclib"] if tag.startswith("darwin") else ["-shared", "-fPIC"]
    return ([compiler] + shared + ["-O3", "-std=c99", "-fno-math-errno", "-fvisibility=hidden", "-Isources", "-o", out]
            + [f"sources/{n}" for n in source_files if n.endswith(".c")] + ["-lm", "-lpthread"])


def _command_text(cmd) -> str:
    return " ".join(shlex.quote(c) for c in cmd)


# ---------------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------------
@dataclass
class FmuExport:
    """What :func:`export_fmu` wrote."""
    path: str
    identifier: str
    guid: str
    binary: str | None             # archive path of the binary, None for a source FMU
    command: list                  # the compiler command (run inside the extracted FMU)
    message: str = ""              # how to build the binary, for a source FMU
    warnings: list = field(default_factory=list)


def _source_set(spec, guid, ident) -> dict:
    files = {}
    files.update(kernel_source_files())
    files.update(wrapper_source_files())
    files["model_data.c"] = model_data_c(spec, guid, ident)
    return files


def write_fmu(spec: ModelSpec, path, compiler="auto", source: dict | None = None) -> FmuExport:
    """Write the FMU of *spec* to *path* (atomically).

    compiler : "auto" (find one), None (source FMU only) or a compiler command.
    """
    path = str(path)
    ident = model_identifier(spec.name)
    guid = model_guid(spec)
    files = _source_set(spec, guid, ident)
    order = sorted(files, key=lambda n: (not n.endswith(".h"), n))
    tag = platform_tag()
    cc = find_compiler() if compiler == "auto" else compiler
    cmd = compile_command(ident, order, cc or "cc", tag)
    binary = None
    failure = ""
    with tempfile.TemporaryDirectory(prefix="vm-fmu-") as tmp:
        src = Path(tmp, "sources")
        src.mkdir()
        for n, text in files.items():
            Path(src, n).write_text(text, encoding="utf-8")
        if cc and tag and not tag.startswith("win"):
            Path(tmp, "binaries", tag).mkdir(parents=True)
            try:
                r = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=300)
                if r.returncode == 0:
                    binary = cmd[cmd.index("-o") + 1]
                else:
                    failure = (r.stderr or r.stdout).strip().splitlines()[-1:] or [""]
                    failure = f"compiling with {cc} failed ({failure[0]})"
            except (OSError, subprocess.TimeoutExpired) as e:
                failure = f"compiling with {cc} failed ({e})"
        xml = model_description_xml(spec, guid, ident, order)
        doc = json.dumps(_model_document(spec, source), indent=1, allow_nan=False) + "\n"
        with atomic_path(path) as tmpzip:
            with zipfile.ZipFile(tmpzip, "w", zipfile.ZIP_DEFLATED) as z:
                z.writestr("modelDescription.xml", xml)
                for n in order:
                    z.writestr(f"sources/{n}", files[n])
                if binary:
                    z.write(Path(tmp, binary), binary)
                z.writestr(MODEL_RESOURCE, doc)
    message = ""
    if not binary:
        why = failure or ("no C compiler was found (looked for $CC, sysconfig's CC, cc, gcc, clang)"
                          if tag and not tag.startswith("win") else
                          f"binaries are compiled at export only on Linux and macOS (this is {tag})")
        message = (f"{path} is a source FMU ({why}). To add its binary, extract it (it is a zip "
                   f"archive) and run in the extracted folder:\n    {_command_text(cmd)}\n"
                   "then zip the folder's contents again (or give the folder to the importer).")
    return FmuExport(path=path, identifier=ident, guid=guid, binary=binary, command=cmd,
                     message=message, warnings=list(spec.warnings))


def export_fmu(mdb, name: str, path, recruitment=None, outputs=None, compiler="auto") -> FmuExport:
    """Write muscle *name* of muscle database *mdb* as an FMI 2.0 co-simulation FMU."""
    if not isinstance(name, str):
        names = list(name)
        if len(names) != 1:
            raise ModelError(f"an FMU holds one muscle; {len(names)} were named "
                             f"({', '.join(map(repr, names))}): export them one by one")
        name = names[0]
    spec = from_database(mdb, name, recruitment=recruitment, outputs=outputs)
    from .export import _source
    return write_fmu(spec, path, compiler=compiler, source=_source(mdb))


def read_fmu_model(path) -> dict:
    """The model document embedded in FMU *path* (resources/model.json)."""
    try:
        with zipfile.ZipFile(path) as z:
            data = z.read(MODEL_RESOURCE)
    except (zipfile.BadZipFile, KeyError):
        raise FileFormatError(path, "is not an FMU written by Virtual Muscle (no "
                              f"{MODEL_RESOURCE} in the archive)") from None
    except IsADirectoryError:
        raise FileFormatError(path, "is a folder, not an FMU") from None
    try:
        doc = json.loads(data.decode("utf-8"))
        entry = doc["muscles"][0]
        str(entry["name"])
    except (UnicodeDecodeError, ValueError, KeyError, IndexError, TypeError):
        raise FileFormatError(path, f"damaged FMU: unreadable {MODEL_RESOURCE}") from None
    return doc


def fmu_muscle_name(path) -> str:
    return str(read_fmu_model(path)["muscles"][0]["name"])


def rebuild_fmu(path, mdb, recruitment=None, outputs=None, compiler="auto") -> dict:
    """Regenerate FMU *path* from the current databases by its muscle's name
    (like the model-file rebuild). The report says what happened:
    ``{"rebuilt": [name] or [], "kept": [] or [name], "export": FmuExport or None}``."""
    doc = read_fmu_model(path)
    entry = doc["muscles"][0]
    name = str(entry["name"])
    if name not in mdb:
        return {"rebuilt": [], "kept": [name], "export": None}
    res = export_fmu(mdb, name, path, recruitment=recruitment,
                     outputs=outputs if outputs is not None else entry.get("outputs"),
                     compiler=compiler)
    return {"rebuilt": [name], "kept": [], "export": res}
