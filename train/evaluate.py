"""``python -m train.evaluate``: see :mod:`train.reporting.evaluate`."""

from .reporting.evaluate import main

if __name__ == "__main__":
    raise SystemExit(main())
