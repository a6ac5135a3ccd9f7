"""vm-muscles: build muscle databases, preview them, export models.

``vm-muscles [FILE] [--screenshot PNG]``; without FILE an untitled copy of
the shipped sample muscle database opens.
"""
from __future__ import annotations

import sys

from vm_gui.common.appbase import make_app, parse_args, save_screenshot


def _batch_prompts():
    """Prompts for --screenshot: nothing is asked, messages go to stderr."""
    from vm_gui.common.prompts import PromptService

    class BatchPrompts(PromptService):
        def _say(self, title, text):
            print(f"vm-muscles: {title}: {text}", file=sys.stderr)

        def question(self, title, text, default=True):
            self._say(title, text)
            return False

        def choice(self, title, text, options, default=0):
            self._say(title, text)
            return None

        def item(self, title, label, items, current=0):
            self._say(title, label)
            return None

        def text(self, title, label, default=""):
            return None

        def open_file(self, *a, **k):
            return None

        def save_file(self, *a, **k):
            return None

        def unsaved_changes(self, name):
            return "discard"

        info = warning = error = _say

    return BatchPrompts()


def main(argv=None) -> int:
    args = parse_args("vm-muscles", "Virtual Muscle: build muscle databases and export muscle models", argv)
    app = make_app(bool(args.screenshot))
    from .window import MusclesWindow
    w = MusclesWindow(prompts=_batch_prompts() if args.screenshot else None)
    if args.file:
        if not w.open_path(args.file):
            if args.screenshot:
                print(f"vm-muscles: cannot open {args.file}", file=sys.stderr)
                return 1
    if args.screenshot:
        # select a few muscles so that the preview shows an overlay
        n = min(2, len(w.mdb.muscles))
        if n:
            w.select_rows(list(range(n)))
        w.preview.protocol.setCurrentIndex(max(w.preview.protocol.findData("tetanus"), 0))
        rc = save_screenshot(w, args.screenshot, 1500, 950)
        w.undo_stack.setClean()
        w.close()
        return rc
    w.show()
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
