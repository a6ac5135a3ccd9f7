"""The simulator: runnable muscle models, exported model files, batch runs.

>>> import vm_core                                            # doctest: +SKIP
>>> model = vm_core.build_model(mdb, "Brachialis", recruitment="natural-continuous")
>>> result = model.simulate(t, length_m, activation)          # result.force in N
"""
from __future__ import annotations

from .model import Model, SimResult
from .spec import STRATEGIES, ModelError, ModelSpec, from_database, normalize_strategy
from .export import (EXPORT_EXTENSIONS, MODEL_FORMAT, export_file, export_fmu, export_models, load_model,
                     model_names, read_model_file, rebuild_models)


def build_model(muscle_db, name: str, recruitment: str | None = None, outputs=None,
                initial: str = "equilibrium", mode: str = "fast", **options) -> Model:
    """Build a runnable model of muscle *name* of *muscle_db*.

    Runs the build-time checks of SPEC 1.4 and 2.2 (a refusal raises
    :class:`ModelError` naming the fiber type or muscle, the field and the
    rule); their warnings (units with PCSA 0) are in ``model.spec.warnings``.

    Parameters
    ----------
    muscle_db : MuscleDatabase
    name : str
        Muscle name.
    recruitment : str, optional
        'natural-discrete-bc', 'natural-discrete', 'natural-continuous' or
        'intramuscular-fes'; default the database's stored strategy.
    outputs : list of str, optional
        Additional outputs; default the database's.
    initial : {"equilibrium", "closed-form"}
        Initial fascicle length: the exact passive equilibrium, or the
        original's closed-form guess.
    mode : {"fast", "reference"}
        The C kernel's fixed-step scheme (internal step <= 1 ms), or scipy's
        BDF on the C kernel's full right-hand side with its analytic
        Jacobian at tight tolerances (``method="Radau"`` is accepted too,
        but Radau can stall at the exact resting equilibrium, SPEC 5).
    options
        Passed to :class:`Model`: ``hmax`` (fast-mode internal step, s;
        default 1 ms), ``rtol``, ``atol``, ``method`` (reference mode).
    """
    spec = from_database(muscle_db, name, recruitment=recruitment, outputs=outputs)
    return Model(spec, initial=initial, mode=mode, **options)


__all__ = ["Model", "SimResult", "ModelSpec", "ModelError", "STRATEGIES", "build_model", "from_database",
           "normalize_strategy", "export_models", "load_model", "model_names", "read_model_file",
           "rebuild_models", "MODEL_FORMAT", "export_file", "export_fmu", "EXPORT_EXTENSIONS"]

from .batch import simulate_batch  # noqa: E402

__all__ += ["simulate_batch"]
