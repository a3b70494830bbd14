"""``python -m train``: see :mod:`train.cli`."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
