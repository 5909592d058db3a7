"""``python -m mwnav``: the same as the ``mwnav`` command."""

from mwnav.cli.main import main

raise SystemExit(main())
