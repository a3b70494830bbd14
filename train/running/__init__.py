"""Running: one training of ``python -m train``, from the command line to the run directory.

:mod:`.cli` (the argparse of ``python -m train``) -> :mod:`.runconfig` (the request resolved
once, over :mod:`.config`, the YAML hyperparameters) -> :mod:`.run` (build, learn, save, report)
with :mod:`.envs` (the training and EvalCallback envs; :mod:`.replay`, failure replay),
:mod:`.callbacks`, :mod:`.bc` (the optional behaviour-cloned warm start), :mod:`.rundir` (the run
directory and its metadata), :mod:`.seeds` (which scenario stream each env draws) and
:mod:`.threads` (one compute thread per run, JAX's included).
"""
