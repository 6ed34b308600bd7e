"""Environments and what the method needs of them.

- ``labelling``: labellers, ``(obs, info) -> frozenset`` of the propositions that hold;
- ``loading``: environments and labellers named on the command line (``--env``,
  ``--env-arg``, ``--labeller``), and the object catalogue of an env;
- ``wrappers``: :class:`~ltlaux.envs.wrappers.TaskWrapper`, the product of an env and a
  task as a Gymnasium env (for Stable-Baselines3, cleanrl);
- ``arrays``: :class:`~ltlaux.envs.arrays.ArrayWorld`, dynamics given as arrays;
- ``office_tasks``, ``craft_tasks``: the peers' task suites (reward_machines' Office and
  Craft tasks as formulas and reward-machine files) on homegrid's Office and Craft worlds;
- ``examples``: small example worlds for doctests, tests and notebooks.
"""
