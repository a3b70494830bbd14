"""``python -m train.rllib``: see :mod:`train.distributed.rllib`."""

from .distributed.rllib import main

if __name__ == "__main__":
    raise SystemExit(main())
