"""The ltlaux exception hierarchy.

Each layer owns the base of its own errors, so that imports only point from
``ltlaux`` to ``automata`` and ``homegrid``:

- ``automata.AutomataError`` (formulas, automata): ``FormulaError(ValueError)``,
  ``AutomatonLimitError``;
- ``homegrid.HomeGridError`` (maps, catalogues): ``MapError(ValueError)``,
  ``CatalogueError(ValueError)``;
- ``ltlaux.LtlauxError`` (the method): ``ConfigError(ValueError)``,
  ``CheckpointError``, ``EncoderError``, ``GenerationError(ValueError)``, ``EnvError``
  (the user's environment or labeller failed while a run used it), ``DescriberError``
  (a language model that writes descriptions failed to load or to answer).

``USER_ERRORS`` is the tuple the command line turns into a one-line message and
exit code 2.

>>> issubclass(ConfigError, LtlauxError) and issubclass(ConfigError, ValueError)
True
"""

from __future__ import annotations

from automata.errors import AutomataError
from homegrid.errors import HomeGridError


class LtlauxError(Exception):
    """Base of the errors raised by the ``ltlaux`` package itself.

    >>> from ltlaux.learning import TrainConfig
    >>> try:
    ...     TrainConfig(steps=-1)
    ... except LtlauxError as exc:
    ...     print(type(exc).__name__, exc)
    ConfigError expected steps an integer >= 0, got -1
    """


class ConfigError(LtlauxError, ValueError):
    """A configuration value is out of range or of the wrong kind.

    >>> from ltlaux.generation.descriptions import resolve_source
    >>> resolve_source("poems")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a description source 'descriptions', 'names', 'masked' or a callable, got 'poems'
    """


class CheckpointError(LtlauxError):
    """A checkpoint is missing, truncated, corrupted or of another format version.

    >>> from ltlaux.learning.checkpoint import read_checkpoint
    >>> read_checkpoint("no/such.ckpt")
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a readable checkpoint file, got FileNotFoundError: No such file or directory in no/such.ckpt
    """


class EncoderError(LtlauxError):
    """An embedding model could not be loaded or produced unusable output.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> HashingEncoder(dim=0)
    Traceback (most recent call last):
    ...
    ltlaux.errors.EncoderError: expected a positive dimension, got 0
    """


class GenerationError(LtlauxError, ValueError):
    """Auxiliary tasks could not be generated as asked (e.g. too few candidates).

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.baselines import random_sequential_tasks
    >>> pots = [O(name="pot", zone="kitchen", description="a pot"), O(name="pan", zone="kitchen", description="a pan")]
    >>> random_sequential_tasks(pots, 1, 5, seed=0)
    Traceback (most recent call last):
    ...
    ltlaux.errors.GenerationError: expected 5 distinct sequences of 1 of 2 objects, got only 2 possible
    """


class EnvError(LtlauxError):
    """The user's environment or labeller failed during a run: it raised, or returned
    something no letter can be made of. The message names the source and the step.

    >>> from ltlaux.envs.labelling import label_step
    >>> label_step(lambda obs, info: 3, 7, {})
    Traceback (most recent call last):
    ...
    ltlaux.errors.EnvError: expected the labeller <lambda> to return a frozenset of proposition names, got int 3 at observation 7
    """


class DescriberError(LtlauxError):
    """A language model that writes object descriptions could not be loaded, or did not answer usably.

    >>> from ltlaux.generation.describe import OpenAIDescriber
    >>> OpenAIDescriber("ftp://example", model="m")
    Traceback (most recent call last):
    ...
    ltlaux.errors.DescriberError: expected an http:// or https:// endpoint, got 'ftp://example'
    """


USER_ERRORS: tuple[type[BaseException], ...] = (AutomataError, HomeGridError, LtlauxError)

__all__ = [
    "LtlauxError",
    "ConfigError",
    "CheckpointError",
    "EncoderError",
    "GenerationError",
    "EnvError",
    "DescriberError",
    "USER_ERRORS",
]
