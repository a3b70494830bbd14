"""Global state belongs to the user: rendering, the paper figures and the train plots never call
``matplotlib.use`` (the backend stays whatever the user chose), and ``tether_env`` draws without
importing ``pyplot``."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

_PROBE = """
import json, sys, tempfile
from pathlib import Path
import matplotlib

def refuse(*args, **kwargs):
    raise AssertionError(f"matplotlib.use{args} called")

matplotlib.use = refuse
import gymnasium as gym
import numpy as np
import tether_env
from tether_env.paper.plots import plot_out_of_plane

env = gym.make("tether_env/Deploy-v1", render_mode="rgb_array")
env.reset(seed=0)
frame = env.render()
anomaly = np.linspace(0.0, 6.0, 50)
case = {"anomaly": anomaly, "spin_rate": 0.6, "eta_rate": 0.1, "verdict": "taut",
        "eta1": 0.01 * np.sin(anomaly), "strain": np.ones((50, 3)) * 1e-5}
path = Path(tempfile.mkdtemp()) / "fig4.png"
plot_out_of_plane({"cases": [case]}, path)
print(json.dumps({
    "frame": list(frame.shape), "png": path.read_bytes()[:4] == b"\\x89PNG",
    "pyplot": "matplotlib.pyplot" in sys.modules,
    "backend": matplotlib.get_backend(),
}))
"""


def test_render_and_paper_figures_leave_the_backend_and_pyplot_alone():
    # the user's choice: svg, a headless backend that is not Agg (an explicit backend also keeps
    # get_backend() from importing pyplot to resolve the default)
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", _PROBE],
        capture_output=True,
        text=True,
        env={**os.environ, "MPLBACKEND": "svg"},
    )
    assert out.returncode == 0, out.stderr[-2000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result == {
        "frame": [360, 640, 3],
        "png": True,
        "pyplot": False,
        "backend": "svg",
    }


@pytest.fixture
def refuse_backend_switch(monkeypatch):
    import matplotlib

    def refuse(*args, **kwargs):
        raise AssertionError(f"matplotlib.use{args} called")

    backend = matplotlib.get_backend()
    monkeypatch.setattr(matplotlib, "use", refuse)
    yield
    assert matplotlib.get_backend() == backend


def test_train_plots_never_switch_the_backend(tmp_path, refuse_backend_switch):
    pytest.importorskip("stable_baselines3")
    from train.reporting.aggregate import plot_curves
    from train.reporting.evaluate import main

    args = ["--env", "tether_env/Deploy-v0", "--policy", "damper", "--episodes", "2"]
    assert main([*args, "--out", str(tmp_path / "eval"), "-v", "0"]) == 0
    assert (tmp_path / "eval" / "success_rate.png").is_file()
    run = {"run": "s0", "curve": (np.array([1, 2]), np.array([0.5, 1.0])), "env_id": "E"}
    run["baselines"] = {"damper": {"success_rate": 1.0}}
    plot_curves([run], tmp_path / "curve.png")
    assert (tmp_path / "curve.png").read_bytes()[:4] == b"\x89PNG"
