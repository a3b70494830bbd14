"""``python -m train.decentralised``: see :mod:`train.studies.decentralised`."""

from .studies.decentralised import main

if __name__ == "__main__":
    raise SystemExit(main())
