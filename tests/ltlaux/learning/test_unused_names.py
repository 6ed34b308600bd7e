"""A task proposition the labeller never gives (a typo) is warned about once, after a short probe."""

from __future__ import annotations

import re
import warnings

import gymnasium

from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.learning import TrainConfig, UnusedNamesWarning, train
from ltlaux.learning.trainer import PROBE_STEPS


def _lake():
    return gymnasium.make("FrozenLake-v1", is_slippery=False)


def _unused(caught):
    return [str(w.message) for w in caught if issubclass(w.category, UnusedNamesWarning)]


def _run(task, steps, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(_lake(), task, labeller=frozen_lake_labeller, behaviour="random", steps=steps, seed=0, **kw)
    return _unused(caught)


def test_a_typo_is_warned_once_after_the_probe_with_the_likely_spelling():
    got = _run("F(gaol & F hole)", 3 * PROBE_STEPS, config=TrainConfig(eval_interval=PROBE_STEPS))
    assert got == [f"task propositions the labeller never gave in {PROBE_STEPS:,} steps: gaol; names it gave that "
                   "no task uses: goal (a typo?)"]


def test_a_run_shorter_than_the_probe_is_checked_at_its_end():
    assert _run("F gaol", 500) == ["task propositions the labeller never gave in 500 steps: gaol; names it gave "
                                   "that no task uses: goal, hole (a typo?)"]


def test_extra_labeller_names_alone_are_fine():
    assert _run("F goal", 2_000) == []          # the labeller also names holes; no task reads them


def test_a_name_the_labeller_never_gives_without_a_candidate():
    # every name it gave is used by some task: no spelling to suggest
    got = _run("F(goal & F corner)", 500, )
    assert got == ["task propositions the labeller never gave in 500 steps: corner; names it gave that no task "
                   "uses: hole (a typo?)"]
    assert _run("F(goal | hole | corner)", 500) == [
        "task propositions the labeller never gave in 500 steps: corner (it gave goal, hole; a name it does not "
        "produce?)"]


def test_the_envs_own_labels_are_not_probed():
    import homegrid

    env = gymnasium.wrappers.RecordEpisodeStatistics(homegrid.make())      # a wrapper: the step route
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(env, "F(microwave & F stove)", behaviour="random", steps=500, seed=0, route="step")
    assert _unused(caught) == []


def test_the_cli_says_it_in_one_line(capsys):
    from ltlaux.cli import main

    code = main(["train", "F(gaol & F hole)", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false",
                 "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--steps", "1000", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 0
    assert re.search(r"^ltlaux train: warning: task propositions the labeller never gave in 1,000 steps: gaol; "
                     r"names it gave that no task uses: goal \(a typo\?\)$", err, re.M)


def test_a_run_advanced_in_stretches_probes_after_the_probe_not_after_the_first_stretch():
    # the paper experiment advances eval_interval by eval_interval: a goal first reached after 1,000 steps is no typo
    from ltlaux.learning import Trainer

    trainer = Trainer.create(_lake(), "F goal", labeller=frozen_lake_labeller, behaviour="random",
                             config=TrainConfig(steps=3 * PROBE_STEPS, eval_interval=50))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for stop in range(50, 3 * PROBE_STEPS + 1, 50):
            trainer.advance(stop)
    assert _unused(caught) == [] and trainer._probed


def test_names_a_labeller_declares_are_trusted_and_others_still_warned():
    """A goal no random walk reached yet is no typo when the labeller says it gives it
    (``minigrid_labeller.propositions``); a name outside its declaration is still a typo."""
    def declaring(obs, info):
        return frozenset({"hole"} if obs in (5, 7, 11, 12) else ())      # never "goal" in these runs

    declaring.propositions = frozenset({"goal", "hole"})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(_lake(), "F(goal & F hole)", labeller=declaring, behaviour="random", steps=500, seed=0)
        train(_lake(), "F(gaol & F hole)", labeller=declaring, behaviour="random", steps=500, seed=0)
    assert _unused(caught) == ["task propositions the labeller never gave in 500 steps: gaol (it gave hole; a name "
                               "it does not produce?)"]
    from ltlaux.envs.minigrid import minigrid_labeller

    assert {"key", "door", "goal", "red_ball", "yellow_key", "green_goal"} <= minigrid_labeller.propositions
