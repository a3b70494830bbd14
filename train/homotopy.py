"""``python -m train.homotopy``: see :mod:`train.studies.homotopy`."""

from .studies.homotopy import main

if __name__ == "__main__":
    raise SystemExit(main())
