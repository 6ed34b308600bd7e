"""Counterfactual learning of a target task and its auxiliary tasks: one pipeline, two learners.

The pipeline, written once (one job a file):

- ``tasks`` (formulas and automata in, early acceptance) and ``states`` (the merged
  automaton states of every task, with each transition's reward and end);
- ``sources`` (exact arrays, the route decision) and ``stepping`` (any Gymnasium env
  through its ``step`` and a labeller): where experience comes from;
- ``counters`` (the run's counter vector), ``behaviour``, ``config`` (what both learners'
  settings share), ``learner`` (what a learner provides);
- ``trainer`` (the loop), ``train`` (:func:`train`, :func:`resume`), ``results``;
- ``evaluation`` (what a greedy evaluation gives), ``optimum`` (exact optima by BFS),
  ``policies`` (policies out, rollouts through the Gymnasium API);
- ``persistence`` (save, load, warm start) and ``checkpoint`` (the file format);

and beneath it the two learners: ``tabular/`` (a Q table per automaton state, compiled
updates: ``bank``, ``kernel``, ``rollouts``, ``learner``) and ``deep/`` (one network and a
replay buffer of counterfactual rows: ``config``, ``features``, ``network``, ``replay``,
``learner``, and ``sb3`` for Stable-Baselines3).

>>> from ltlaux.learning import train, TrainConfig, DeepConfig, TrainingRun, PolicyBank
>>> BEHAVIOURS, DeepConfig().learner
(('epsilon-greedy', 'random', 'round-robin'), 'deep')
"""

from ltlaux._moved import getattr_for
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.checkpoint import FORMAT_VERSION, read_checkpoint, write_checkpoint
from ltlaux.learning.config import BEHAVIOURS, RunConfig, TrainConfig
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.evaluation import Evaluation
from ltlaux.learning.learner import Learner
from ltlaux.learning.optimum import Optimum, distances, task_optimum
from ltlaux.learning.persistence import load_bank
from ltlaux.learning.policies import Policy, PolicyEvaluation, evaluate
from ltlaux.learning.results import LearningCurves, Run, TrainingRun
from ltlaux.learning.sources import WorldLike, exact_world, world_of
from ltlaux.learning.states import TaskStates, build_states
from ltlaux.learning.tabular.bank import PolicyBank, build_bank
from ltlaux.learning.tabular.rollouts import greedy_evaluation
from ltlaux.learning.tasks import DfaLike, EarlyAcceptanceWarning, RewardMachineLike, early_acceptance
from ltlaux.learning.train import resume, train
from ltlaux.learning.trainer import NeverSatisfiedWarning, Trainer, UnusedNamesWarning

__all__ = [
    "BEHAVIOURS",
    "Behaviour",
    "DeepConfig",
    "DfaLike",
    "EarlyAcceptanceWarning",
    "NeverSatisfiedWarning",
    "UnusedNamesWarning",
    "Evaluation",
    "FORMAT_VERSION",
    "Learner",
    "LearningCurves",
    "Optimum",
    "Policy",
    "PolicyBank",
    "PolicyEvaluation",
    "RewardMachineLike",
    "Run",
    "RunConfig",
    "TaskStates",
    "TrainConfig",
    "Trainer",
    "TrainingRun",
    "WorldLike",
    "build_bank",
    "build_states",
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
