"""Model menu: export muscles to a runnable model file or one muscle as an
FMU, rebuild an existing model file or FMU.

The files are written by the core (``vm_core.export_models``,
``vm_core.rebuild_models``, ``vm_core.model.fmu``); this module only asks
the questions.
"""
from __future__ import annotations

import os

MODEL_FILTER = "Virtual Muscle model (*.json);;All files (*)"
FMU_FILTER = "FMI 2.0 co-simulation FMU (*.fmu);;All files (*)"
REBUILD_FILTER = "Model file or FMU (*.json *.fmu);;All files (*)"


def _find(*names):
    """The first of the core's model-file functions *names* that exists
    (``vm_core.model`` or its ``export`` module), else None."""
    import importlib
    for modname in ("vm_core.model", "vm_core.model.export"):
        try:
            mod = importlib.import_module(modname)
        except ImportError:
            continue
        for n in names:
            f = getattr(mod, n, None)
            if f is not None:
                return f
    return None


def _core_function(window, *names):
    f = _find(*names)
    if f is None:
        window.prompts.error("Model files not available",
                             f"the simulator offers none of {', '.join(names)} (vm_core.model)")
    return f


def export_model(window) -> str | None:
    """Export the selected named muscles (asks for one when none is selected).
    Returns the file written, or None."""
    mdb = window.mdb
    rows = [r for r in window.selected_rows() if mdb.muscles[r].name]
    names = [mdb.muscles[r].name for r in rows]
    if not names:
        all_names = [m.name for m in mdb.muscles if m.name]
        if not all_names:
            window.prompts.error("Export model", "No named muscle to export")
            return None
        ans = window.prompts.item("Export model", "Muscle to export:", all_names)
        if ans is None:
            return None
        names = [ans]
    indices = [mdb.index(n) for n in names]
    if not window.confirm_checks(indices, what="export"):
        return None
    fn = _core_function(window, "export_models")
    if fn is None:
        return None
    base = names[0] if len(names) == 1 else "muscles"
    folder = os.path.dirname(mdb.path) if mdb.path else os.getcwd()
    suggested = os.path.join(folder, "".join(c if c.isalnum() or c in "-_" else "_" for c in base)
                             + ".model.json")
    path = window.prompts.save_file("Export model", MODEL_FILTER, suggested)
    if not path:
        return None
    try:
        warnings = fn(mdb, names, path, recruitment=mdb.recruitment, outputs=list(mdb.outputs))
    except Exception as e:  # the core's ModelError / ValidationError / OSError
        window.prompts.error("Cannot export the model", window.refusal_text(e))
        return None
    msg = f"Exported {', '.join(names)} ({mdb.recruitment}) to {path}"
    if warnings:
        window.prompts.warning("Exported with warnings", "\n".join(map(str, warnings)))
    window.statusBar().showMessage(msg, 10000)
    return path


def export_fmu(window) -> str | None:
    """Export one muscle (the selected one, else asked for) as an FMU.
    Returns the file written, or None."""
    from vm_core.model import fmu
    mdb = window.mdb
    names = [mdb.muscles[r].name for r in window.selected_rows() if mdb.muscles[r].name]
    if len(names) != 1:
        all_names = names or [m.name for m in mdb.muscles if m.name]
        if not all_names:
            window.prompts.error("Export as FMU", "No named muscle to export")
            return None
        ans = window.prompts.item("Export as FMU", "An FMU holds one muscle. Muscle to export:",
                                  all_names)
        if ans is None:
            return None
        names = [ans]
    if not window.confirm_checks([mdb.index(names[0])], what="export"):
        return None
    folder = os.path.dirname(mdb.path) if mdb.path else os.getcwd()
    suggested = os.path.join(folder, fmu.model_identifier(names[0]) + ".fmu")
    path = window.prompts.save_file("Export as FMU", FMU_FILTER, suggested)
    if not path:
        return None
    res = _with_wait_cursor(window, f"Compiling the FMU of {names[0]}…", fmu.export_fmu, mdb,
                            names[0], path, recruitment=mdb.recruitment, outputs=list(mdb.outputs))
    if isinstance(res, Exception):  # the core's ModelError / ValidationError / OSError
        window.prompts.error("Cannot export the FMU", window.refusal_text(res))
        return None
    _fmu_report(window, res)
    return path


def _with_wait_cursor(window, message, fn, *args, **kw):
    """fn(*args, **kw) under a wait cursor (an FMU export compiles C for a
    few seconds); returns its result or the exception it raised."""
    from PySide6.QtCore import Qt
    from PySide6.QtWidgets import QApplication
    window.statusBar().showMessage(message)
    QApplication.setOverrideCursor(Qt.WaitCursor)
    QApplication.processEvents()
    try:
        return fn(*args, **kw)
    except Exception as e:
        return e
    finally:
        QApplication.restoreOverrideCursor()


def _fmu_report(window, res) -> None:
    if res.warnings:
        window.prompts.warning("Exported with warnings", "\n".join(map(str, res.warnings)))
    if not res.binary:
        window.prompts.info("FMU without a binary", res.message)
    window.statusBar().showMessage(
        f"Exported {res.identifier} to {res.path} (FMI 2.0 co-simulation"
        + (")" if res.binary else ", sources only)"), 10000)


def rebuild_model(window):
    """Regenerate the muscles of a model file (or the muscle of an FMU) whose
    names match this database. Returns the core's report (rebuilt and
    untouched names) or None."""
    path = window.prompts.open_file("Rebuild existing model", REBUILD_FILTER)
    if not path:
        return None
    if str(path).lower().endswith(".fmu"):
        return _rebuild_fmu(window, path)
    fn = _core_function(window, "rebuild_models", "rebuild_model_file")
    if fn is None:
        return None
    mdb = window.mdb
    try:
        in_file = _model_names(path)
    except Exception:  # an unreadable file: the core's rebuild reports it below
        in_file = None
    if in_file is not None:
        idx = [mdb.index(n) for n in in_file if n in mdb]
        if idx and not window.confirm_checks(idx, what="rebuild"):
            return None
    try:
        report = fn(path, mdb, recruitment=mdb.recruitment)
    except Exception as e:
        window.prompts.error("Cannot rebuild the model", window.refusal_text(e))
        return None
    window.prompts.info("Rebuild existing model", _report_text(path, report))
    return report


def _rebuild_fmu(window, path):
    from vm_core.model import fmu
    mdb = window.mdb
    try:
        name = fmu.fmu_muscle_name(path)
        if name in mdb and not window.confirm_checks([mdb.index(name)], what="rebuild"):
            return None
    except Exception as e:
        window.prompts.error("Cannot rebuild the FMU", window.refusal_text(e))
        return None
    report = _with_wait_cursor(window, f"Rebuilding {path}…", fmu.rebuild_fmu, path, mdb,
                               recruitment=mdb.recruitment)
    if isinstance(report, Exception):
        window.prompts.error("Cannot rebuild the FMU", str(report))
        return None
    window.prompts.info("Rebuild existing model", _report_text(path, report))
    if report.get("export") is not None:
        _fmu_report(window, report["export"])
    return report


def _model_names(path):
    f = _find("model_names")
    return None if f is None else list(f(path))


def _report_text(path, report) -> str:
    if isinstance(report, dict):
        rebuilt = report.get("rebuilt", [])
        kept = report.get("kept", report.get("unchanged", report.get("not_found", [])))
        lines = [f"{path}:", "Rebuilt: " + (", ".join(rebuilt) or "none")]
        if kept:
            lines.append("Left as they were (no muscle of that name here): " + ", ".join(kept))
        return "\n".join(lines)
    rebuilt = getattr(report, "rebuilt", None)
    if rebuilt is not None:
        kept = getattr(report, "kept", None) or getattr(report, "unchanged", None) or []
        return "\n".join([f"{path}:", "Rebuilt: " + (", ".join(rebuilt) or "none")]
                         + (["Left as they were: " + ", ".join(kept)] if kept else []))
    if isinstance(report, (list, tuple)):
        return f"{path}:\nRebuilt: " + (", ".join(map(str, report)) or "none")
    return f"{path}: {report}"
