"""``python -m train.baseline_table``: see :mod:`train.reporting.baseline_table`."""

from .reporting.baseline_table import main

if __name__ == "__main__":
    raise SystemExit(main())
