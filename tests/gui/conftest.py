"""GUI tests: every test starts from, and leaves, vm-fibertypes' default view
settings (the drawn set and the plot settings are remembered in QSettings)."""
import pytest

from vm_gui.common.recent import settings as app_settings
from vm_gui.fibertypes import curvespanel
from vm_gui.fibertypes.window import RECENT_NAME


@pytest.fixture(autouse=True)
def fresh_fibertypes_view_settings():
    def clear():
        s = app_settings(RECENT_NAME)
        s.remove(curvespanel.VIEW_GROUP)
        s.sync()
    clear()
    yield
    clear()
