"""Studies: experiments on the benchmark itself, built from the running and reporting groups.

:mod:`.homotopy` (the learnability landscape: the return along the path from the zero action to
a classical controller, ``python -m train.homotopy``), :mod:`.feasibility` (is every scenario
saveable by some action sequence? ``python -m train.feasibility``) and :mod:`.decentralised`
(shared-parameter PPO over the satellites and what local control loses against central control,
``python -m train.decentralised``).
"""
