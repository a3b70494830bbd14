"""``python -m train.aggregate``: see :mod:`train.reporting.aggregate`."""

from .reporting.aggregate import main

if __name__ == "__main__":
    raise SystemExit(main())
