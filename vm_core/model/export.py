"""Exported model files: self-contained JSON that runs without the databases.

A model file holds one or more muscles, each with every constant at full
precision (general parameters, per-fiber-type coefficients, unit PCSAs and
thresholds), its recruitment strategy and its chosen outputs::

    {"format": "virtual-muscle/model", "version": 1, "muscles": [ ... ]}
"""
from __future__ import annotations

import json
import os

from ..errors import FileFormatError
from ..io.atomic import atomic_write_text
from .model import Model
from .spec import ModelError, ModelSpec, from_database

MODEL_FORMAT = "virtual-muscle/model"
VERSION = 1


def _document(specs, source: dict) -> dict:
    from .. import __version__
    return {"format": MODEL_FORMAT, "version": VERSION, "written_by": f"virtual-muscle {__version__}",
            "source": source, "muscles": [s.to_dict() for s in specs]}


def _source(mdb) -> dict:
    return {"muscle_database": mdb.path or "", "fiber_type_database": mdb.fiber_type_db.path or
            mdb.fiber_type_path or ""}


def _write(path, doc: dict) -> None:
    atomic_write_text(path, json.dumps(doc, indent=1, allow_nan=False) + "\n")


def export_models(mdb, names, path, recruitment=None, outputs=None) -> list[str]:
    """Write muscles *names* of *mdb* as one runnable model file.

    Parameters
    ----------
    mdb : MuscleDatabase
    names : str or list of str
        Muscle names.
    path : str or Path
        The model file (.json), or an FMU (.fmu: one muscle, see
        :func:`vm_core.model.fmu.export_fmu`).
    recruitment : str, optional
        Strategy key; default the database's stored one.
    outputs : list of str, optional
        Additional outputs; default the database's.

    Returns
    -------
    list of str
        Warnings of the build checks (e.g. units with PCSA 0); for a source
        FMU (no C compiler found) also the command that builds its binary.
    """
    if isinstance(names, str):
        names = [names]
    if not names:
        raise ModelError("no muscle named to export")
    ext = os.path.splitext(str(path))[1].lower()
    if ext not in EXPORT_EXTENSIONS:       # SPEC 8: a .json model file or a .fmu, nothing else
        raise ModelError(f"{path}: export writes a .json model file or a .fmu FMU, "
                         f"not {ext or 'a file without extension'!r}")
    if ext == ".fmu":
        return export_file(mdb, names, path, recruitment=recruitment, outputs=outputs)
    specs = [from_database(mdb, n, recruitment=recruitment, outputs=outputs) for n in names]
    _write(path, _document(specs, _source(mdb)))
    warnings = []
    for s in specs:
        warnings += [f"{s.name}: {w}" for w in s.warnings]
    return warnings


#: Extensions ``export`` writes (SPEC 8): the JSON model file, or an FMU.
EXPORT_EXTENSIONS = (".json", ".fmu")


def export_fmu(mdb, name: str, path, recruitment=None, outputs=None):
    """Write muscle *name* as an FMI 2.0 co-simulation FMU (SPEC 8); the
    writer is :func:`vm_core.model.fmu.export_fmu` (returns its FmuExport)."""
    from .fmu import export_fmu as write
    return write(mdb, name, path, recruitment=recruitment, outputs=outputs)


def export_file(mdb, names, path, recruitment=None, outputs=None) -> list[str]:
    """Export by the extension of *path*: ``.json`` (a model file holding
    *names*) or ``.fmu`` (exactly one muscle).  Any other extension is
    refused before anything is written.  Returns the build checks' warnings."""
    if isinstance(names, str):
        names = [names]
    ext = os.path.splitext(str(path))[1].lower()
    if ext not in EXPORT_EXTENSIONS:
        raise ModelError(f"{path}: export writes a .json model file or a .fmu FMU, not {ext or 'a file without extension'!r}")
    if ext == ".fmu":
        if len(names) != 1:
            raise ModelError(f"{path}: an FMU holds one muscle; {len(names)} were named")
        res = export_fmu(mdb, names[0], path, recruitment=recruitment, outputs=outputs)
        # a source FMU (no C compiler found): the command that builds its binary
        return [f"{names[0]}: {w}" for w in res.warnings] + ([res.message] if res.message else [])
    return export_models(mdb, names, path, recruitment=recruitment, outputs=outputs)


def read_model_file(path) -> dict:
    """The parsed document of a model file, checked for its format."""
    from ..io import format_version, parse_json_bytes, read_file_bytes
    data = read_file_bytes(path, "model file")
    try:
        doc = parse_json_bytes(data, path, "model file")
    except FileFormatError as e:
        raise FileFormatError(path, f"not a Virtual Muscle model file ({e.reason})") from None
    if not isinstance(doc, dict) or doc.get("format") != MODEL_FORMAT:
        fmt = doc.get("format") if isinstance(doc, dict) else None
        hint = "; it is a database: open it with vm_core.load" if isinstance(fmt, str) and \
            fmt.startswith("virtual-muscle/") else ""
        raise FileFormatError(path, f"not a Virtual Muscle model file{hint}")
    if not isinstance(doc.get("muscles"), list) or not doc["muscles"]:
        raise FileFormatError(path, "model file lists no muscles")
    for k, m in enumerate(doc["muscles"]):
        if not isinstance(m, dict):
            raise FileFormatError(path, f"muscles[{k}] = {m!r:.40} must be an object describing one muscle")
    doc["version"] = format_version(doc.get("version", 1), path, VERSION, "model format")
    return doc


def _entry_name(m) -> str:
    return str(m.get("name", "")) if isinstance(m, dict) else repr(m)


def model_names(path) -> list[str]:
    """Names of the muscles in model file *path*."""
    return [_entry_name(m) for m in read_model_file(path)["muscles"]]


def load_model(path, muscle: str | None = None, mode: str = "fast", initial: str = "equilibrium") -> Model:
    """Load a runnable model from an exported file; no database needed.

    Parameters
    ----------
    path : str or Path
    muscle : str, optional
        Which muscle, required when the file holds several.
    mode : {"fast", "reference"}
    initial : {"equilibrium", "closed-form"}
    """
    doc = read_model_file(path)
    entries = doc["muscles"]
    names = [_entry_name(m) for m in entries]
    if muscle is None:
        if len(entries) != 1:
            raise ModelError(f"{path} holds {len(entries)} muscles ({', '.join(names)}); name one with muscle=")
        entry = entries[0]
    else:
        if muscle not in names:
            raise ModelError(f"{path} has no muscle {muscle!r}; it holds {', '.join(names)}")
        entry = entries[names.index(muscle)]
    try:
        spec = ModelSpec.from_dict(entry)
    except (ModelError, ValueError) as e:
        raise FileFormatError(path, f"model of {_entry_name(entry)!r} refused: {e}") from None
    return Model(spec, initial=initial, mode=mode)


def rebuild_models(path, mdb, recruitment=None, outputs=None) -> dict:
    """Regenerate, from the current databases and strategy, the muscles of
    model file *path* whose names *mdb* has; keep the others as they are.
    An FMU (.fmu) is regenerated by its muscle's name the same way.

    Returns
    -------
    dict
        ``{"rebuilt": [names], "kept": [names not in mdb]}``.
    """
    if str(path).lower().endswith(".fmu"):
        from .fmu import rebuild_fmu
        return rebuild_fmu(path, mdb, recruitment=recruitment, outputs=outputs)
    doc = read_model_file(path)
    rebuilt, kept, new_entries = [], [], []
    specs = {}
    for entry in doc["muscles"]:
        name = _entry_name(entry)
        if name in mdb:
            spec = from_database(mdb, name, recruitment=recruitment,
                                 outputs=outputs if outputs is not None else entry.get("outputs"))
            specs[name] = spec
            new_entries.append(spec.to_dict())
            rebuilt.append(name)
        else:
            new_entries.append(entry)
            kept.append(name)
    doc["muscles"] = new_entries
    doc["source"] = _source(mdb)
    _write(path, doc)
    return {"rebuilt": rebuilt, "kept": kept}
