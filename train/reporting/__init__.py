"""Reporting: what a trained agent or a classical controller scores on the held-out episodes.

:mod:`.evaluate` (the held-out table, plots and JSON of ``python -m train.evaluate``, and a run's
own report), :mod:`.aggregate` (results over training seeds, ``python -m train.aggregate``),
:mod:`.baseline_table` (the shipped agents and baselines of every task), :mod:`.ship` (a run
copied into ``agents/pretrained`` with its held-out results) and :mod:`.tables` (the one
Markdown table helper).
"""
