"""``python -m train.control_precision``: see :mod:`train.studies.control_precision`."""

from .studies.control_precision import main

if __name__ == "__main__":
    raise SystemExit(main())
