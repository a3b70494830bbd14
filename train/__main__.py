"""``python -m train``: see :mod:`train.running.cli`."""

from .running.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
