"""Command line: ``python -m tether_env.paper --out DIR [--quick]``."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path

from ..cli import ArgumentParser, writable_dir
from .claims import claims, claims_markdown
from .plots import (
    plot_eccentricity,
    plot_equilibrium_strains,
    plot_manoeuvre,
    plot_mass_ratios,
    plot_out_of_plane,
    plot_spin_rate,
    plot_stiffness_ratio,
    plot_tether_length,
)
from .studies import (
    DEFAULT_CONFIG,
    QUICK_CONFIG,
    StudyConfig,
    study_deployment,
    study_eccentricity,
    study_equilibrium_strains,
    study_mass_ratios,
    study_out_of_plane,
    study_retrieval,
    study_spin_rate,
    study_stiffness_ratio,
    study_tether_length,
)
from .verdicts import VERDICTS

STUDIES = {
    "spin_rate": (study_spin_rate, plot_spin_rate, "fig02_03_spin_rate.png"),
    "equilibrium_strains": (
        study_equilibrium_strains,
        plot_equilibrium_strains,
        "fig03_equilibrium_strains.png",
    ),
    "out_of_plane": (study_out_of_plane, plot_out_of_plane, "fig04_out_of_plane.png"),
    "mass_ratios": (study_mass_ratios, plot_mass_ratios, "fig05_mass_ratios.png"),
    "tether_length": (study_tether_length, plot_tether_length, "fig06_tether_length.png"),
    "deployment": (
        study_deployment,
        lambda d, p: plot_manoeuvre(
            d, p, "Fig 7: deployment 500 m -> 1 km, beta'_0 = 10, sine law"
        ),
        "fig07_deployment.png",
    ),
    "retrieval": (
        study_retrieval,
        lambda d, p: plot_manoeuvre(d, p, "Fig 8: retrieval 1 km -> 500 m, sine law"),
        "fig08_retrieval.png",
    ),
    "stiffness_ratio": (study_stiffness_ratio, plot_stiffness_ratio, "fig09_stiffness_ratio.png"),
    "eccentricity": (study_eccentricity, plot_eccentricity, "fig10_eccentricity.png"),
}


def run_all(out: Path, cfg: StudyConfig) -> list[dict]:
    """Run every study, write its figure, then claims.md and claims.json; return the rows."""
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for k, (name, (study, plot, filename)) in enumerate(STUDIES.items(), start=1):
        print(f"paper study {k}/{len(STUDIES)}: {name}", file=sys.stderr, flush=True)
        results[name] = study(cfg)
        plot(results[name], out / filename)
    rows = claims(results, cfg)
    (out / "claims.md").write_text(claims_markdown(rows, cfg))
    (out / "claims.json").write_text(json.dumps(rows, indent=2))
    return rows


def parser() -> ArgumentParser:
    """The command line's options."""
    parser = ArgumentParser(
        prog="python -m tether_env.paper",
        description="Reproduce the paper's studies and check its claims.",
    )
    parser.add_argument("--out", type=writable_dir, required=True, help="output directory")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="short runs, for CI (52 s of CPU time on one core, measured 2026-12-18)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m tether_env.paper --out DIR [--quick]``."""
    args = parser().parse_args(argv)
    cfg = QUICK_CONFIG if args.quick else DEFAULT_CONFIG
    rows = run_all(args.out, cfg)
    counts = {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    print(f"wrote {len(STUDIES)} figures and {len(rows)} claims to {args.out}: {counts}")
    return 0
