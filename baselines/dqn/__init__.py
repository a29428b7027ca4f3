"""The seed paper's DQN (Mnih et al. 2013 as configured in Alam et al., "AI on the Water", Table 1) in torch.

- :mod:`.train`: the training loop top to bottom (epsilon-greedy acting, replay, the TD gradient step with
  ``torch.optim.Adam``, the soft target update), logs, periodic checkpoints, exact resume, the plot, ``cli_main``.
- :mod:`.config`: frozen configurations (``PAPER_STATIC``, ``PAPER_DYNAMIC`` and documented improvements).
- :mod:`.network`: the 128-128 tanh Q-network (a plain ``nn.Module``) and its numpy mirror for acting.
- :mod:`.replay`: a preallocated uniform replay buffer.
- :mod:`.checkpoint`: the checkpoint format (state dicts, ``torch.load(weights_only=True)``) and its validation.
- :mod:`.evaluate`: greedy evaluation on held-out seeds and the model card.
- :mod:`.policy`: :class:`DQNPolicy`, the Policy protocol over a checkpoint.
- :mod:`.demonstrations`: demonstration sets for DQN from demonstrations (the plan search's winning plans as
  action sequences, rebuilt into transitions by replay).
- :mod:`.dagger`: DAgger-style label sets (the plan search's actions from states a network itself visits,
  verified and rebuilt into transitions by replay).
- :mod:`.select`: the checkpoint-selection rule on validation seeds and the fixed cases.

torch is imported by the submodules that need it, not here.
"""
