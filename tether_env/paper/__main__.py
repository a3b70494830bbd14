"""``python -m tether_env.paper --out DIR [--quick]``."""

from .cli import main

raise SystemExit(main())
