"""The simulator: numeric model description, compiled kernels, model objects.

Public entry points (re-exported by :mod:`vm_core`)::

    build_model(muscle_db, name, recruitment=None, outputs=None,
                initial="equilibrium", mode="fast") -> Model
    load_model(path, muscle=None) -> Model
    export_models(muscle_db, names, path, recruitment=None, outputs=None)
    rebuild_model_file(path, muscle_db, recruitment=None, out=None) -> list[str]
"""
from .spec import (ModelSpec, ModelError, STRATEGIES, OUTPUTS, STRATEGY_LABELS,
                   from_database, normalize_strategy)
from .model import Model, SimResult

__all__ = ["ModelSpec", "ModelError", "STRATEGIES", "OUTPUTS", "STRATEGY_LABELS",
           "from_database", "normalize_strategy", "Model", "SimResult", "build_model"]


def build_model(muscle_db, name, recruitment=None, outputs=None, initial="equilibrium",
                mode="fast", **kw) -> Model:
    """Build a runnable model of muscle ``name`` (build-time checks of SPEC 1.4, 2.2)."""
    spec = from_database(muscle_db, name, recruitment=recruitment, outputs=outputs)
    return Model(spec, initial=initial, mode=mode, **kw)
