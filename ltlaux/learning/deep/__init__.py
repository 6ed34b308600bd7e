"""Counterfactual deep RL: one DQN over every automaton state of every task (torch, CPU).

For environments too large for the tabular policy bank (continuous or image
observations, large houses): every real transition is relabelled for every
non-terminal automaton state of every task, as CRM does, and one task-conditioned
Q-network learns the target and all auxiliary tasks from the one behaviour's experience.

>>> from ltlaux.learning.deep import DeepConfig, train_deep, StateSpace
>>> DeepConfig().relabel
'all'
"""

from ltlaux.learning.deep.config import RELABEL_MODES, DeepConfig
from ltlaux.learning.deep.features import CallableFeatures, Features, MultiOneHot, OneHot, Scaled, features_for
from ltlaux.learning.deep.network import QNetwork
from ltlaux.learning.deep.relabel import StateSpace, relabel, relabel_reference
from ltlaux.learning.deep.replay import ReplayBuffer
from ltlaux.learning.deep.train import DeepCurves, DeepRun, DeepTrainer, resume_deep, task_optimum_steps, train_deep

__all__ = [
    "RELABEL_MODES",
    "CallableFeatures",
    "DeepConfig",
    "DeepCurves",
    "DeepRun",
    "DeepTrainer",
    "Features",
    "MultiOneHot",
    "OneHot",
    "QNetwork",
    "ReplayBuffer",
    "Scaled",
    "StateSpace",
    "features_for",
    "relabel",
    "relabel_reference",
    "resume_deep",
    "task_optimum_steps",
    "train_deep",
]
