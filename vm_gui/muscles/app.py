"""vm-muscles: build muscle databases, preview them, export models.

``vm-muscles [FILE] [--fiber-types FT] [--screenshot PNG]``; without FILE an
untitled copy of the shipped sample muscle database opens (with only
``--fiber-types FT``, a new muscle database on FT).
"""
from __future__ import annotations

import sys

from vm_gui.common.appbase import make_app, parse_args, save_screenshot


def main(argv=None) -> int:
    args = parse_args("vm-muscles", "Virtual Muscle: build muscle databases and export muscle models", argv,
                      fiber_types=True)
    app = make_app(bool(args.screenshot))
    from vm_gui.common.prompts import BatchPrompts
    from .window import MusclesWindow
    w = MusclesWindow(prompts=BatchPrompts("vm-muscles") if args.screenshot else None)
    if args.file or args.fiber_types:
        ok = (w.open_path(args.file, fiber_types=args.fiber_types) if args.file
              else w.new_on_fiber_types(args.fiber_types))
        if not ok:
            print(f"vm-muscles: cannot open {args.file or args.fiber_types}", file=sys.stderr)
            if args.screenshot:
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
