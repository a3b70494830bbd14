"""``python -m train.feasibility``: see :mod:`train.studies.feasibility`."""

from .studies.feasibility import main

if __name__ == "__main__":
    raise SystemExit(main())
