"""The ten tasks of reward_machines' Craft world (``CraftWorld-v0``), as LTL and as RMs.

Each task is given twice: as an LTLf formula and as reward_machines' reward-machine text
file (``ltlaux/data/craft/t1.txt`` ... ``t10.txt``, its files with a comment added on the
first line, read by :func:`automata.load_reward_machine`). The names are the recipes of
Andreas et al.'s Minecraft-like domain that the machines' shapes follow (reward_machines'
files name no objects; the letters are its propositions ``a``..``h``): e.g. t1 "plank" is
``a`` then ``b``, t6 "bed" is (``a`` then ``b``) and ``d`` in either order, then ``c``.

In the Craft world every cell holds at most one object, so a step's letter is empty or
one proposition (:data:`CRAFT_LETTERS`). On every sequence of these letters, of any length,
the formula and the RM file give the same reward and the same end at every step:
:func:`first_disagreement` explores every pair of states the two machines reach together
(``tests/ltlaux/envs/test_craft_tasks.py``). On letters with two propositions they may differ (in
``F (a & F b)`` one step with both ``a`` and ``b`` is enough; the RM reads ``a`` and waits for
``b``); no Craft map has such a cell. The RM files never fall off their machine on these
letters, so the fall-off reward of reward_machines' code (see ``ltlaux.envs.office_tasks``) plays no
part here.

:data:`CRAFT_OPTIMAL_STEPS` gives, for each of reward_machines' maps ``map_0`` ..
``map_10``, the fewest steps from the start to each task's reward (BFS over cells x
automaton states); its experiments (``scripts/run_craft.sh``, ``Craft-M1-v0`` ..
``Craft-M10-v0``) use maps 1 to 10, and :data:`CRAFT_MAP` (map 1) is the one ltlaux's
benchmark uses by default. The maps are not shipped here (``homegrid.craft``).

>>> [name for name, _ in CRAFT_TASKS][:4]
['plank', 'stick', 'cloth', 'rope']
>>> craft_reward_machine(10).propositions
('a', 'b', 'c', 'f', 'h')
>>> CRAFT_OPTIMAL_STEPS[CRAFT_MAP]
(30, 11, 24, 22, 37, 53, 46, 33, 61, 55)
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Protocol

import automata

#: ``(name, formula)`` of the ten tasks, in reward_machines' order t1..t10.
CRAFT_TASKS: tuple[tuple[str, str], ...] = (
    ("plank", "F (a & F b)"),
    ("stick", "F (a & F c)"),
    ("cloth", "F (d & F e)"),
    ("rope", "F (d & F b)"),
    ("bridge", "F (a & F (f & F e)) | F (f & F (a & F e))"),
    ("bed", "F (a & F (b & F (d & F c))) | F (a & F (d & F (b & F c))) | F (d & F (a & F (b & F c)))"),
    ("axe", "F (a & F (c & F (f & F b))) | F (a & F (f & F (c & F b))) | F (f & F (a & F (c & F b)))"),
    ("shears", "F (a & F (f & F c)) | F (f & F (a & F c))"),
    ("gold", "F (a & F (f & F (e & F g))) | F (f & F (a & F (e & F g)))"),
    ("gem", "F (a & F (c & F (f & F (b & F h)))) | F (a & F (f & F (c & F (b & F h))))"
            " | F (f & F (a & F (c & F (b & F h))))"),
)
#: The formulas alone, t1..t10.
CRAFT_FORMULAS: tuple[str, ...] = tuple(f for _, f in CRAFT_TASKS)
#: The letters of a Craft world: nothing, or one of its objects ``a``..``h``.
CRAFT_LETTERS: tuple[frozenset[str], ...] = (frozenset(),) + tuple(frozenset(x) for x in "abcdefgh")
#: The map reward_machines' Craft experiments start with (``Craft-M1-v0``, ``map_1.txt``).
CRAFT_MAP = 1
#: Per map index 0..10: fewest steps from the start to each task's reward, t1..t10
#: (BFS over world x automaton, the same for the formulas and the RM files). Read-only.
CRAFT_OPTIMAL_STEPS: Mapping[int, tuple[int, ...]] = MappingProxyType({
    0: (42, 40, 29, 30, 31, 52, 48, 40, 38, 68),
    1: (30, 11, 24, 22, 37, 53, 46, 33, 61, 55),
    2: (32, 26, 19, 30, 43, 41, 46, 34, 73, 54),
    3: (22, 34, 27, 29, 37, 46, 46, 34, 69, 57),
    4: (18, 27, 19, 14, 33, 33, 48, 32, 53, 58),
    5: (21, 25, 9, 19, 24, 37, 47, 43, 26, 62),
    6: (28, 23, 39, 28, 41, 61, 47, 37, 58, 50),
    7: (23, 24, 33, 37, 34, 38, 55, 34, 44, 61),
    8: (25, 39, 24, 31, 58, 50, 59, 40, 70, 85),
    9: (22, 31, 23, 18, 37, 43, 52, 31, 51, 83),
    10: (32, 14, 26, 16, 36, 47, 44, 24, 61, 55),
})


class StepMachine(Protocol):
    """Anything with an ``initial`` state and ``step(q, letter) -> (q', reward, done)``
    (:class:`automata.RewardMachine`, :class:`automata.ImportedRewardMachine`)."""

    @property
    def initial(self) -> int: ...

    def step(self, q: int, letter: Iterable[str] | str) -> tuple[int, float, bool]: ...


def craft_rm_path(task: int) -> Path:
    """Path of reward_machines' RM file of task ``task`` (1..10).

    >>> craft_rm_path(10).name
    't10.txt'
    >>> craft_rm_path(11)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a Craft task number 1..10, got 11
    """
    if task not in range(1, 11) or isinstance(task, bool):
        from ltlaux.errors import ConfigError

        raise ConfigError(f"expected a Craft task number 1..10, got {task!r}")
    return Path(str(resources.files("ltlaux") / "data" / "craft" / f"t{task}.txt"))


def craft_reward_machine(task: int) -> automata.ImportedRewardMachine:
    """reward_machines' reward machine of task ``task`` (1..10), imported from its text file.

    >>> craft_reward_machine(6).num_states                 # states 0, 1, 3..6 and the terminal sink
    7
    """
    return automata.load_reward_machine(craft_rm_path(task))


def first_disagreement(a: StepMachine, b: StepMachine,
                       letters: Sequence[frozenset[str]] = CRAFT_LETTERS) -> tuple[frozenset[str], ...] | None:
    """A shortest word over ``letters`` after which ``a`` and ``b`` give a different reward or end
    at the last step; ``None`` if there is none, of any length.

    Breadth-first over the pairs of states the two machines reach together on the same
    word, stopping a word where both end: every word is covered, since a pair's future
    depends only on the pair.

    >>> ltl, rm = automata.reward_machine("F (a & F b)"), craft_reward_machine(1)
    >>> first_disagreement(ltl, rm) is None
    True
    >>> [sorted(x) for x in first_disagreement(ltl, rm, [frozenset(), frozenset("ab")])]   # a and b at once
    [['a', 'b']]
    """
    start = (a.initial, b.initial)
    seen = {start}
    queue: deque[tuple[tuple[int, int], tuple[frozenset[str], ...]]] = deque([(start, ())])
    while queue:
        (qa, qb), word = queue.popleft()
        for letter in letters:
            na, ra, da = a.step(qa, letter)
            nb, rb, db = b.step(qb, letter)
            if (ra, da) != (rb, db):
                return (*word, letter)
            if not da and (na, nb) not in seen:
                seen.add((na, nb))
                queue.append(((na, nb), (*word, letter)))
    return None


__all__ = ["CRAFT_TASKS", "CRAFT_FORMULAS", "CRAFT_LETTERS", "CRAFT_MAP", "CRAFT_OPTIMAL_STEPS",
           "craft_rm_path", "craft_reward_machine", "first_disagreement"]
