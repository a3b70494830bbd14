"""End-to-end check of ``python -m tether_env.paper --quick``: real figures and a claims table
whose key rows agree with the paper where the physics does."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tether_env import paper

MIN_DISTINCT_GREY_LEVELS = 10
# the module's tests share one --quick run (27 s): one xdist worker takes them all
pytestmark = pytest.mark.xdist_group("paper_quick_run")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert paper.main(["--quick", "--out", str(out)]) == 0
    return out


def test_figures_are_real_images(quick_run):
    import matplotlib.image as mpimg

    for _, _, filename in paper.STUDIES.values():
        path = quick_run / filename
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", filename
        pixels = mpimg.imread(path)
        assert pixels.ndim == 3 and pixels.shape[0] > 100 and pixels.shape[1] > 100
        grey = np.round(pixels[..., :3].mean(axis=-1) * 255)
        assert np.unique(grey).size > MIN_DISTINCT_GREY_LEVELS, f"{filename} looks blank"


def _rows(quick_run):
    return {row["claim"]: row for row in json.loads((quick_run / "claims.json").read_text())}


@pytest.mark.parametrize(
    "claim",
    [
        "Critical spin, equal masses, Eq 33 (closed form)",
        "Retrograde critical spin, Eq 33 (closed form)",
        "Critical spin, equal masses (simulated)",
        "Critical spin mu = (0.2/0.4/0.4), Eq 54 (closed form)",
        "Critical spin mu = (0.6/0.2/0.2), Eq 54 (closed form)",
        "Critical spin mu = (0.333/0.167/0.5), Eq 54 (closed form)",
        "(C_t)_cr at beta'_0 = 0.6, Eq 34",
        "Deployment critical spin 500 m -> 1 km, Eq 64",
        "Fig 2: beta'_0 = 0.5 is unstable (slack)",
        "Fig 2: beta'_0 = 0.6 is stable",
        "Fig 3: analytic tensions (Eqs 14-30) match the simulation",
        "Period of tether oscillation",
        "Fig 4: eta'_0 = 0.2 at beta'_0 = 0.6 is slack",
        "Fig 4: eta'_0 = 0.2 at beta'_0 = 0.7 is stable",
        "Fig 7: fast deployment slackens a tether",
        "Breathing frequency at 1000 m (beta' = 1.75), cycles/orbit",
        "Spin after deployment, Eq 63",
        "Fig 9: C_t < 5 ends unstable",
        "Fig 10: e = 0.001 stable",
        "Fig 10: e = 0.2 slackens the tethers",
    ],
)
def test_key_claims_agree(quick_run, claim):
    row = _rows(quick_run)[claim]
    assert row["verdict"] == "agrees", row


def test_markdown_table_has_every_claim(quick_run):
    text = (quick_run / "claims.md").read_text()
    assert "| Claim | Paper | Computed | Verdict |" in text
    rows = _rows(quick_run)
    for claim in rows:
        assert claim.replace("|", "\\|") in text
    assert {row["verdict"] for row in rows.values()} <= {"agrees", "disagrees", "ambiguous"}
    # honest verdicts: the simulated unequal-mass critical spin departs from Eq 54
    assert rows["Critical spin mu = (0.2/0.4/0.4) (simulated, paper's start)"]["verdict"] == (
        "disagrees"
    )
