"""Counterfactual learning of a target task and its auxiliary tasks: the policy bank.

One file per job:

- ``sources`` (exact-array worlds, the route decision) and ``stepping`` (any Gymnasium
  env through its ``step`` and a labeller): where experience comes from;
- ``tasks``: formulas and automata in; ``product``: the policy bank;
- ``kernel``: the compiled updates; ``trainer``: the loop; ``train``: the entry points;
- ``results``, ``persistence`` (save / load; ``checkpoint`` is the file format);
- ``evaluation`` (greedy rollouts and exact optima on arrays), ``policies`` (policies
  out, and rollouts through the Gymnasium API on any env);
- ``config``, ``behaviour``; ``examples``: a tiny world for examples.

>>> from ltlaux.learning import train, TrainConfig, TrainingRun, PolicyBank
>>> BEHAVIOURS
('epsilon-greedy', 'random', 'round-robin')
"""

from ltlaux._moved import getattr_for
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.checkpoint import FORMAT_VERSION, read_checkpoint, write_checkpoint
from ltlaux.learning.config import BEHAVIOURS, TrainConfig
from ltlaux.learning.evaluation import Evaluation, Optimum, distances, greedy_evaluation, task_optimum
from ltlaux.learning.persistence import load_bank
from ltlaux.learning.policies import Policy, PolicyEvaluation, evaluate
from ltlaux.learning.product import PolicyBank, build_bank
from ltlaux.learning.results import LearningCurves, TrainingRun
from ltlaux.learning.sources import WorldLike, exact_world, world_of
from ltlaux.learning.tasks import DfaLike, EarlyAcceptanceWarning, RewardMachineLike, early_acceptance
from ltlaux.learning.train import resume, train
from ltlaux.learning.trainer import Trainer

__all__ = [
    "BEHAVIOURS",
    "Behaviour",
    "DfaLike",
    "EarlyAcceptanceWarning",
    "Evaluation",
    "FORMAT_VERSION",
    "LearningCurves",
    "Optimum",
    "Policy",
    "PolicyBank",
    "PolicyEvaluation",
    "RewardMachineLike",
    "TrainConfig",
    "Trainer",
    "TrainingRun",
    "WorldLike",
    "build_bank",
    "distances",
    "early_acceptance",
    "evaluate",
    "exact_world",
    "greedy_evaluation",
    "load_bank",
    "read_checkpoint",
    "resolve_behaviour",
    "resume",
    "task_optimum",
    "train",
    "world_of",
    "write_checkpoint",
]

#: Names that moved out of this package (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
