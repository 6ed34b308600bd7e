"""The paper experiment's run with the deep learner: ``experiment paper --learner deep``.

:func:`run_one_deep` is :func:`ltlaux.experiments.paper.run_one` for the counterfactual
DQN: the same conditions (``baseline1`` is the random behaviour, every other condition
epsilon-greedy on the target), the same JSON-ready fields, so the report, the claims and
the figures read it unchanged. The normalised return of a greedy rollout is
``gamma ** (n - 1) / gamma ** (d - 1)`` for a success in ``n`` steps against the BFS
optimum ``d`` (0 for a failure, ``nan`` without an optimum). The network's settings are
:data:`PAPER_DEEP`; ``epsilon``, ``gamma`` and ``horizon`` come from the paper config.

>>> from ltlaux.experiments.config import PaperConfig
>>> cfg = PaperConfig(learner="deep").with_changes(steps=400, eval_interval=200, horizon=50)
>>> r = run_one_deep("ours", 0, "F fridge", ["F stove"], cfg)
>>> r.steps, r.optimal_steps, r.bank_states, len(r.visits)
([0, 200, 400], [23, 22], 2, 609)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["PAPER_DEEP", "run_one_deep"]

#: The network settings of the deep paper runs (the rest of :class:`ltlaux.learning.deep.DeepConfig` at its defaults).
PAPER_DEEP: dict[str, Any] = {"hidden": (128, 128), "batch_size": 128, "epsilon_decay_steps": 10_000}


def _normalised(success: np.ndarray, lengths: np.ndarray, optimum: Sequence[int], gamma: float) -> np.ndarray:
    out = np.full(success.shape, np.nan)
    for t, d in enumerate(optimum):
        if d >= 1:
            out[:, t] = np.where(success[:, t], gamma ** (lengths[:, t] - 1.0) / gamma ** (d - 1.0), 0.0)
    return out


def run_one_deep(condition: str, seed: int, task: str, aux: Sequence[str], cfg: Any) -> Any:
    """Train one condition with one seed with :mod:`ltlaux.learning.deep`; a :class:`~ltlaux.experiments.records.RunRecord`.

    ``epsilon``, ``gamma``, ``horizon``, ``steps`` and ``eval_interval`` come from
    ``cfg.train_for(condition, seed)`` (``alpha`` and ``q_init`` do not apply).

    >>> from ltlaux.experiments.config import PaperConfig
    >>> cfg = PaperConfig(learner="deep").with_changes(steps=100, eval_interval=100, horizon=20)
    >>> r = run_one_deep("baseline1", 1, "F fridge", [], cfg)
    >>> r.behaviour, r.train["learner"], r.aux_final_success, r.optimal_steps
    ('random', 'deep', [], [-1])
    """
    import warnings

    import torch

    from ltlaux.learning.deep import DeepConfig, DeepTrainer
    from ltlaux.experiments.paper import record_from_curves

    torch.set_num_threads(1)
    env = cfg.make_env()
    behaviour = "random" if condition == "baseline1" else "epsilon-greedy"
    tcfg = cfg.train_for(condition, seed)
    dcfg = DeepConfig(gamma=tcfg.gamma, epsilon=tcfg.epsilon, horizon=tcfg.horizon, steps=tcfg.steps,
                      eval_interval=tcfg.eval_interval, seed=seed, **PAPER_DEEP)
    began = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        trainer = DeepTrainer.create(env, task, list(aux), behaviour, dcfg)
    online = [float("nan")]
    episodes, accepted = 0, 0
    for stop in [*range(tcfg.eval_interval, tcfg.steps, tcfg.eval_interval), tcfg.steps]:
        trainer.advance(stop)
        e, a = trainer.episodes, trainer.accepted
        online.append((a - accepted) / (e - episodes) if e > episodes else float("nan"))
        episodes, accepted = e, a
    seconds = time.perf_counter() - began
    run = trainer.result(seconds)
    optimum = list(run.optimal_steps or [-1] * len(run.tasks))
    first = trainer.visits_first if trainer.episodes > 0 else trainer.visits_current
    last = trainer.visits_last if trainer.episodes > 0 else trainer.visits_current
    return record_from_curves(
        condition, seed, task, aux, cfg, env, behaviour=behaviour, train={**dcfg.to_dict(), "learner": "deep"},
        steps=run.curves.steps, success=run.curves.success,
        normalised=_normalised(run.curves.success, run.curves.lengths, optimum, tcfg.gamma), online=online,
        final_success=run.final_success, optimal_steps=optimum, states=run.automaton_states,
        episodes=run.episodes, accepted=trainer.accepted, visits=trainer.visits, first=first, last=last,
        seconds=seconds,
    )
