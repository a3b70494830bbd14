"""``python -m train.ship``: see :mod:`train.reporting.ship`."""

from .reporting.ship import main

if __name__ == "__main__":
    raise SystemExit(main())
