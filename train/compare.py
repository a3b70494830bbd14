"""``python -m train.compare``: see :mod:`train.reporting.compare`."""

from .reporting.compare import main

if __name__ == "__main__":
    raise SystemExit(main())
