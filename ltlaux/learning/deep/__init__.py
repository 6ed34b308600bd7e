"""The deep learner: one task-conditioned Q-network over every automaton state of every task.

For environments the tabular policy bank cannot hold (continuous or image observations,
large houses): the pipeline of :mod:`ltlaux.learning` with a network instead of tables.
Every real transition is stored once and relabelled for every automaton state when a
minibatch is drawn, as CRM does, so one network learns the target and all auxiliary
tasks from the one behaviour's experience. Use it through
``ltlaux.train(env, task, aux, learner="deep", config=DeepConfig(...))``.

- ``config``: :class:`~ltlaux.learning.deep.config.DeepConfig`, every hyperparameter;
- ``features``: what the network reads of an observation (one-hot, per-component
  one-hot, scaled boxes, your own callable);
- ``network``: :class:`~ltlaux.learning.deep.network.QNetwork` and Adam;
- ``replay``: the replay buffer of real transitions, relabelled when sampled;
- ``learner``: :class:`~ltlaux.learning.deep.learner.DeepLearner`, the update and the step hooks;
- ``sb3``: the same counterfactual rows in Stable-Baselines3's DQN (extra ``sb3``).

Importing this package loads nothing (``torch`` comes with ``learner`` and ``network``).
"""
