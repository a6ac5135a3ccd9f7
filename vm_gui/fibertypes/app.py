"""``vm-fibertypes [FILE] [--screenshot PNG]``: the fiber-type editor."""
from __future__ import annotations

import sys

from vm_gui.common.appbase import make_app, parse_args, save_screenshot


def main(argv=None) -> int:
    args = parse_args("vm-fibertypes", "Build and edit Virtual Muscle fiber-type databases "
                      "(the original's BuildFiberTypes).", argv)
    app = make_app(bool(args.screenshot))
    app.setApplicationName("vm-fibertypes")
    from vm_gui.common.prompts import BatchPrompts
    from .window import FiberTypesWindow
    w = FiberTypesWindow(prompts=BatchPrompts("vm-fibertypes") if args.screenshot else None)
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
