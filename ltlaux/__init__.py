"""ltlaux: generate contextually similar auxiliary tasks from one LTL task and learn them all at once.

>>> import ltlaux, homegrid
>>> env = homegrid.make()
>>> cat = env.unwrapped.catalogue
>>> aux = ltlaux.random_sequential_tasks(cat, length=2, n=3, seed=0)
>>> run = ltlaux.train(env, "F(fridge & F stove)", aux, config=ltlaux.TrainConfig(steps=20_000))
>>> len(run.final_success)
4
"""

from ltlaux import _moved

_moved.install()   # old import paths (ltlaux.generate, ltlaux.deep, ...) keep working and warn: ltlaux/_moved.py

from ltlaux.generation.clustering import ObjectClusters, cluster_objects, plot_clusters
from ltlaux.generation.descriptions import DescriptionSource
from ltlaux.generation.describe import Describer, LocalDescriber, OpenAIDescriber, describe
from ltlaux.generation.embeddings import EmbeddingCache, Encoder, HashingEncoder, SentenceTransformerEncoder
from ltlaux.errors import (
    CheckpointError,
    ConfigError,
    DescriberError,
    EncoderError,
    GenerationError,
    LtlauxError,
)
from ltlaux.generation.ucb import DEFAULT_C
from ltlaux.generation.tasks import AuxTask, format_formula
from ltlaux.generation.generate import generate_auxiliary_tasks
from ltlaux.generation.baselines import random_sequential_tasks, random_swap_tasks
from ltlaux.envs.labelling import Labeller, info_labeller
from ltlaux.learning import (
    EarlyAcceptanceWarning,
    NeverSatisfiedWarning,
    UnusedNamesWarning,
    LearningCurves,
    Policy,
    PolicyBank,
    PolicyEvaluation,
    TrainConfig,
    TrainingRun,
    WorldLike,
    evaluate,
    load_bank,
    resume,
    train,
)
from ltlaux.generation.template import TaskTemplate
from ltlaux.envs import wrappers  # ltlaux.wrappers.TaskWrapper: the product as a Gymnasium env

__version__ = "0.1.0"

__all__ = [
    "AuxTask",
    "CheckpointError",
    "ConfigError",
    "DEFAULT_C",
    "Describer",
    "DescriberError",
    "DescriptionSource",
    "EarlyAcceptanceWarning",
    "NeverSatisfiedWarning",
    "UnusedNamesWarning",
    "EmbeddingCache",
    "Encoder",
    "EncoderError",
    "GenerationError",
    "HashingEncoder",
    "Labeller",
    "LearningCurves",
    "LocalDescriber",
    "LtlauxError",
    "ObjectClusters",
    "OpenAIDescriber",
    "Policy",
    "PolicyBank",
    "PolicyEvaluation",
    "SentenceTransformerEncoder",
    "TaskTemplate",
    "TrainConfig",
    "TrainingRun",
    "WorldLike",
    "__version__",
    "cluster_objects",
    "describe",
    "evaluate",
    "format_formula",
    "generate_auxiliary_tasks",
    "info_labeller",
    "load_bank",
    "plot_clusters",
    "random_sequential_tasks",
    "random_swap_tasks",
    "resume",
    "train",
    "wrappers",
]
