"""A PPO baseline for the whole benchmark (issue 13): a Gaussian rudder policy on the ``neighbours`` observation,
trained by :mod:`.train` on a mixture of training distributions (:mod:`.families`) in the batched env.

Modules: :mod:`.network` (actor-critic and the running observation normaliser), :mod:`.checkpoint` (the file format,
atomic writes, refusal with a reason), :mod:`.families` (which distributions, how many copies each, and the training
seeds), :mod:`.train` (the CleanRL-style loop), :mod:`.policy` (the registered ``ppo`` policy).
"""
