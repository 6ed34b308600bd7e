"""The four tasks of reward_machines' Office world (``OfficeWorld-v0``), as LTL and as RMs.

Each task is given twice: as an LTLf formula with the intended meaning (the task
fails, reward 0, as soon as the agent steps on a plant ``n``, in every stage, the last
one included), and as reward_machines' reward-machine text file
(``ltlaux/data/office/t1.txt`` ... ``t4.txt``, read by :func:`automata.load_reward_machine`).
On every sequence of the Office world's letters the two give the same rewards and the
same ends (``tests/ltlaux/envs/test_office_tasks.py`` checks this differentially).

The formulas use ``U`` rather than ``G !n & F(...)``: with ``G`` the trace can be
accepted and later falsified, which the learner does not model (see
``EarlyAcceptanceWarning``); ``!n U (f & (!n U (g & !n)))`` is accepted exactly at the
first visit to the office after coffee with no plant so far, as the reward machine.

>>> [name for name, _ in OFFICE_TASKS]
['coffee', 'mail', 'coffee_and_mail', 'patrol']
>>> rm = office_reward_machine(1)
>>> rm.propositions
('f', 'g', 'n')
>>> OFFICE_OPTIMAL_STEPS
(15, 29, 29, 30)
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import automata

#: ``(name, formula)`` of the four tasks, in reward_machines' order t1..t4.
OFFICE_TASKS: tuple[tuple[str, str], ...] = (
    ("coffee", "!n U (f & (!n U (g & !n)))"),
    ("mail", "!n U (e & (!n U (g & !n)))"),
    ("coffee_and_mail",
     "!n U ((e & (!n U (f & (!n U (g & !n))))) | (f & (!n U (e & (!n U (g & !n))))))"),
    ("patrol", "!n U (a & (!n U (b & (!n U (c & (!n U (d & !n)))))))"),
)
#: The formulas alone, t1..t4.
OFFICE_FORMULAS: tuple[str, ...] = tuple(f for _, f in OFFICE_TASKS)
#: Fewest steps from the start to each task's reward (BFS over world x automaton).
OFFICE_OPTIMAL_STEPS = (15, 29, 29, 30)


def office_rm_path(task: int) -> Path:
    """Path of reward_machines' RM file of task ``task`` (1..4).

    >>> office_rm_path(3).name
    't3.txt'
    """
    if task not in (1, 2, 3, 4):
        from ltlaux.errors import ConfigError

        raise ConfigError(f"expected an Office task number 1..4, got {task!r}")
    return Path(str(resources.files("ltlaux") / "data" / "office" / f"t{task}.txt"))


def office_reward_machine(task: int) -> automata.ImportedRewardMachine:
    """reward_machines' reward machine of task ``task`` (1..4), imported from its text file.

    >>> office_reward_machine(4).num_states                 # states 0..3 and the sink
    5
    """
    return automata.load_reward_machine(office_rm_path(task))


__all__ = ["OFFICE_TASKS", "OFFICE_FORMULAS", "OFFICE_OPTIMAL_STEPS", "office_rm_path", "office_reward_machine"]
