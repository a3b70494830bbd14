"""Path tables (the return from the zero action to each baseline) for env ids, v1 beside v2.

    python benchmarks/homotopy.py                      # Deploy and Retrieve, v2 beside v1
    python benchmarks/homotopy.py --env tether_env/DeployStiff-v2 --episodes 24

Thin wrapper of ``python -m train.homotopy`` (same arguments).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.studies.homotopy import main  # noqa: E402

DEFAULT = [
    "--env", "tether_env/Deploy-v2", "--compare", "tether_env/Deploy-v1",
    "--env", "tether_env/Retrieve-v2", "--compare", "tether_env/Retrieve-v1",
]  # fmt: skip

if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:] or DEFAULT))
