"""automata: formulas, LTLf progression and DFAs (via Spot) for temporally extended tasks.

This package is pure formal methods: it knows nothing of grids, embeddings or
learning. A *letter* is the set of propositions true at one step.

>>> import automata
>>> f = automata.parse("F(kitchen_cabinet & F fridge)")
>>> automata.compile_dfa(f).accepts([set(), {"kitchen_cabinet"}, {"fridge"}])
True
"""

from automata.compiler import cache_size, clear_cache, compile_dfa
from automata.dfa import DFA
from automata.errors import (
    AutomataError,
    AutomatonLimitError,
    FormulaError,
    OptionError,
    RewardMachineError,
    TraceError,
)
from automata.progression import EMPTY, NONEMPTY, accepts_empty, letter_set, progress, progress_trace
from automata.reward_machine import RewardMachine, reward_machine
from automata.rm_text import ImportedRewardMachine, load_reward_machine, parse_reward_machine
from automata.syntax import OP_NAMES, from_graph, parse, propositions, rename, to_graph, to_text

__all__ = [
    "AutomataError",
    "AutomatonLimitError",
    "DFA",
    "EMPTY",
    "FormulaError",
    "ImportedRewardMachine",
    "NONEMPTY",
    "OP_NAMES",
    "OptionError",
    "RewardMachine",
    "RewardMachineError",
    "TraceError",
    "accepts_empty",
    "cache_size",
    "clear_cache",
    "compile_dfa",
    "from_graph",
    "letter_set",
    "load_reward_machine",
    "parse",
    "parse_reward_machine",
    "progress",
    "progress_trace",
    "propositions",
    "rename",
    "reward_machine",
    "to_graph",
    "to_text",
]
