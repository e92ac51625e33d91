"""``python -m deplan.cli``: the ``deplan`` command."""

from deplan.cli import main

raise SystemExit(main())
