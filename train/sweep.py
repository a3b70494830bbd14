"""``python -m train.sweep``: see :mod:`train.distributed.sweep`."""

from .distributed.sweep import main

if __name__ == "__main__":
    raise SystemExit(main())
