"""``python -m navrl.cli``: the ``navrl`` command line."""

from navrl.cli import main

raise SystemExit(main())
