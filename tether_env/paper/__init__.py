"""Reproduce the studies behind the paper's Figs 2-10 and check every quantitative claim.

Run ``python -m tether_env.paper --out DIR [--quick]``. It writes one PNG per study and
``DIR/claims.md`` / ``DIR/claims.json``: each of the paper's quantitative claims with the value
computed here (closed form from ``tether_env.analysis`` and/or full simulation with
``tether_env.physics``) and a verdict (agrees / disagrees / ambiguous) with its evidence.

Modules: ``studies`` (``study_*(config) -> dict``, data only), ``plots`` (``plot_*(data, path)``),
``verdicts`` (the NaN-safe verdict rules), ``claims`` (data -> table rows) and ``cli``
(``main``, ``run_all``, ``STUDIES``). Imports physics and analysis only.
"""

from .claims import claims, claims_markdown
from .cli import STUDIES, main, run_all
from .studies import DEFAULT_CONFIG, QUICK_CONFIG, StudyConfig

__all__ = [
    "DEFAULT_CONFIG",
    "QUICK_CONFIG",
    "STUDIES",
    "StudyConfig",
    "claims",
    "claims_markdown",
    "main",
    "run_all",
]
