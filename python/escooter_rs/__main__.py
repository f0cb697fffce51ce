"""``python -m escooter_rs ...``: the ``escooter`` command line."""

from __future__ import annotations

from .cli.main import main

raise SystemExit(main())
