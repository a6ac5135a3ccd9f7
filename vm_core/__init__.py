"""Virtual Muscle core: databases, rules, files and the simulator (no Qt).

>>> import vm_core
>>> db = vm_core.load("human_fiber_types.mat")      # doctest: +SKIP
>>> db["S"].f05                                     # doctest: +SKIP
12.0
"""
from __future__ import annotations

from .errors import (FiberTypeFileNotFound, FileFormatError, MappingError, ValidationError,
                     VMError)
from .fibertypes import FiberType, FiberTypeDatabase, GeneralParameters
from .muscles import Allocation, Derived, Muscle, MuscleDatabase, derived
from .io import load, load_fiber_types, load_muscles
from . import shipped

__version__ = "0.1.0"

_MODEL_NAMES = ("build_model", "load_model", "export_models", "rebuild_models", "simulate_batch")


def __getattr__(name):
    # The simulator (scipy, the C kernel) is imported only when asked for.
    if name in _MODEL_NAMES:
        from . import model
        return getattr(model, name)
    raise AttributeError(f"module 'vm_core' has no attribute {name!r}")


__all__ = ["load", "load_fiber_types", "load_muscles", "FiberType", "FiberTypeDatabase",
           "GeneralParameters", "Muscle", "MuscleDatabase", "Allocation", "Derived", "derived",
           "VMError", "ValidationError", "FileFormatError", "FiberTypeFileNotFound", "MappingError",
           "shipped", *_MODEL_NAMES]
