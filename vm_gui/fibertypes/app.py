"""``vm-fibertypes [FILE] [--screenshot PNG]``: the fiber-type editor."""
from __future__ import annotations

import sys

from vm_gui.common.appbase import make_app, parse_args, save_screenshot


def _batch_prompts():
    """Prompts for --screenshot: nothing may wait for a user; messages go to stderr."""
    from vm_gui.common.prompts import PromptService

    class BatchPrompts(PromptService):
        def info(self, title, text):
            print(f"{title}: {text}", file=sys.stderr)

        warning = error = info

        def question(self, title, text, default=True):
            return default

        def unsaved_changes(self, name):
            return "discard"

    return BatchPrompts()


def main(argv=None) -> int:
    args = parse_args("vm-fibertypes", "Build and edit Virtual Muscle fiber-type databases "
                      "(the original's BuildFiberTypes).", argv)
    app = make_app(bool(args.screenshot))
    app.setApplicationName("vm-fibertypes")
    from .window import FiberTypesWindow
    w = FiberTypesWindow(prompts=_batch_prompts() if args.screenshot else None)
    if args.file and not w.open_path(args.file, ask=False):
        if args.screenshot:
            print(f"vm-fibertypes: could not open {args.file}", file=sys.stderr)
            return 1
    if args.screenshot:
        return save_screenshot(w, args.screenshot, 1400, 900)
    w.show()
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
