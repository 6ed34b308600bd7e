"""Generating auxiliary tasks from one target task (the paper's sections 5.1 and 5.2).

From the objects to the tasks, one module a step:

- ``descriptions``: the text embedded for each object (descriptions, names, masked);
- ``embeddings`` and ``embedding_cache``: sentence encoders and their on-disk cache;
- ``experience``: object similarity from the agent's own exploration;
- ``context``: where equation (5)'s similarities and clusters come from
  (descriptions, names, masked, experience, hybrid);
- ``discovery``: the objects of an env without a catalogue (what an exploration saw);
- ``clustering``: k-means++ clusters of the object embeddings;
- ``template``: the task's syntax tree with embeddings at its proposition nodes;
- ``ucb``: equation (5), similarity plus an upper-confidence bonus;
- ``generate``: :func:`~ltlaux.generation.generate.generate_auxiliary_tasks`, the paper's rule;
- ``baselines``: random sequential tasks (the paper's Baseline 2) and random swaps;
- ``tasks``: :class:`~ltlaux.generation.tasks.AuxTask`, the formulas' text, task counts.
"""
