"""``python -m train.linear_policy``: see :mod:`train.studies.linear_policy`."""

from .studies.linear_policy import main

if __name__ == "__main__":
    raise SystemExit(main())
