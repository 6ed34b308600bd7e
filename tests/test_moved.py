"""Every public import path of the layout before the move still works, and warns with the new path.

``tests/data/public_names_before_the_move.txt`` lists ``module:name`` for every name in the
``__all__`` of every module of the three packages before the tree was reorganised
(``docs/layout.md``); each must still import.
"""

from __future__ import annotations

import importlib
import sys
import warnings
from pathlib import Path

import pytest

import ltlaux  # noqa: F401  (installs the finder of the old paths)
from ltlaux import _moved

LISTED = [line.split(":") for line in (Path(__file__).parent / "data" / "public_names_before_the_move.txt")
          .read_text(encoding="utf-8").split() if line]


def test_every_old_public_name_still_imports() -> None:
    missing = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        for module, name in LISTED:
            try:
                getattr(importlib.import_module(module), name)
            except (ImportError, AttributeError) as exc:
                missing.append(f"{module}.{name}: {exc}")
    assert len(LISTED) > 500 and missing == []


@pytest.mark.parametrize("old", sorted(_moved.MODULES))
def test_an_old_module_path_warns_with_its_new_one(old) -> None:
    sys.modules.pop(old, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(old)
    assert [str(w.message) for w in caught if w.category is DeprecationWarning] == \
        [f"{old} moved to {_moved.MODULES[old]} (the old path works for one release)"]
    assert module.__name__ == old


@pytest.mark.parametrize(("old", "name"), sorted(_moved.NAMES))
def test_a_moved_name_resolves_to_its_new_home(old, name) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        got = getattr(importlib.import_module(old), name)
    if getattr(got, "__name__", None) == f"{old}.{name}":     # ltlaux.deep.relabel: a function and a module
        got = getattr(got, name)
    assert got is _moved.resolve(_moved.NAMES[(old, name)])


def test_the_deep_learners_old_entry_points_run_on_the_one_pipeline() -> None:
    from ltlaux.envs.examples import line_world

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from ltlaux.deep import DeepConfig, StateSpace, train_deep
        run = train_deep(line_world(3), "F goal", [], "random", DeepConfig(steps=50, eval_interval=50, hidden=(4,)))
        space = StateSpace.from_tasks(["F(a & F b)"])
    assert run.learner == "deep" and run.steps == 50 and space.num_states == 2
