"""``python -m chainsat``: the command line."""

from ._launch import main

raise SystemExit(main())
