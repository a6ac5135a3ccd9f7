"""Builds the C kernel's Python binding (everything else is in pyproject.toml)."""
import sys
from glob import glob

from setuptools import Extension, setup

if sys.platform == "win32":
    cflags = ["/O2"]
    libs = []
else:
    cflags = ["-std=c99", "-O3", "-fno-math-errno"]   # no -ffast-math: NaN checks, reproducibility
    libs = ["m", "pthread"]

setup(ext_modules=[Extension(
    "vm_core.model._vmkernel",
    sources=["vm_core/model/_vmkernel.c"] + sorted(glob("vm_core/model/csrc/*.c")),
    depends=sorted(glob("vm_core/model/csrc/*.h")),
    extra_compile_args=cflags,
    libraries=libs,
)])
