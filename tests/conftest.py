"""Test configuration: Qt runs offscreen; shared fixtures."""
import os
import sys
from pathlib import Path

import tempfile

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
# Recent files and other QSettings go to a throw-away folder, never the user's.
os.environ["XDG_CONFIG_HOME"] = tempfile.mkdtemp(prefix="vm-test-config-")

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _find_reference() -> Path:
    for base in (ROOT.parent / "shared" / "reference", ROOT / "tests" / "data" / "reference"):
        if base.is_dir():
            return base
    return ROOT.parent / "shared" / "reference"


REFERENCE = _find_reference()


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    if not REFERENCE.is_dir():
        pytest.skip("shared/reference fixtures not found")
    return REFERENCE
