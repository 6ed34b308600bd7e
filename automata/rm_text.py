"""Reward machines written in reward_machines' text format (Toro Icarte et al.), imported.

The format, one item a line (``#`` starts a comment)::

    0                                            # the initial state
    [2]                                          # the terminal states
    (0, 0, '!f&!n', ConstantRewardFunction(0))   # (u1, u2, 'dnf', reward)
    (0, 1, 'f&!n', ConstantRewardFunction(0))
    (1, 1, '!g&!n', ConstantRewardFunction(0))
    (1, 2, 'g&!n', ConstantRewardFunction(1))

The file is *parsed* by a small tokenizer, never evaluated: states are integers,
the label condition is a quoted disjunctive normal form (``|`` of ``&`` of literals
``p``, ``!p``, ``True``, ``False``), the reward is a number or
``ConstantRewardFunction(number)``. Semantics are reward_machines' own:

- every terminal state is one absorbing *sink*; transitions out of a terminal state
  are ignored;
- from a state, the transitions are tried in the order their target first appears
  for that state, and the first whose condition holds is taken; when none holds the
  machine falls into the sink with reward 0 (``fall_off="zero"``, the intended
  meaning). reward_machines' own code gives, on falling off, the reward written on the
  state's transition *into* a terminal state, if it has one, because every terminal
  state and the fall-off share its state ``-1``: in the Office tasks a plant in the last
  stage is then rewarded like the goal (its open issue). ``fall_off="reward_machines"``
  reproduces that;
- the episode is over (``done``) exactly when the sink is entered; the reward is the
  one written on the transition taken.

States are numbered ``0..U-1`` (the non-terminal states in increasing order of their
number in the file) and ``U`` (the sink). The initial state reads the first letter of
the trace, as for :class:`automata.RewardMachine`.

>>> rm = parse_reward_machine(EXAMPLE, source="t1.txt")
>>> rm.num_states, rm.initial, rm.propositions, rm.terminal.tolist()
(3, 0, ('f', 'g', 'n'), [False, False, True])
>>> q, r, done = rm.step(rm.initial, {"f"}); (q, r, done)
(1, 0.0, False)
>>> rm.step(q, {"g"})
(2, 1.0, True)
>>> rm.step(q, {"n"})                                   # no transition holds: the sink, 0
(2, 0.0, True)
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from automata.errors import RewardMachineError
from automata.progression import letter_set, trace_letters
from automata.reward_machine import total_reward
from automata.rm_syntax import Cursor, Literal, content_lines, dnf_text, holds, parse_dnf, tokens

EXAMPLE = """0 # initial state
[2] # terminal state
(0,0,'!f&!n',ConstantRewardFunction(0))
(0,1,'f&!n',ConstantRewardFunction(0))
(1,1,'!g&!n',ConstantRewardFunction(0))
(1,2,'g&!n',ConstantRewardFunction(1))
"""

@dataclass(frozen=True)
class ImportedRewardMachine:
    """A reward machine read from reward_machines' text format (see the module docstring).

    The interface is that of :class:`automata.RewardMachine`: ``initial``, ``num_states``,
    ``terminal``, ``propositions``, ``step``, ``tables``, plus ``state_key`` (a hashable
    identity of a state: the machine's digest and the state's number in the file, or
    ``"terminal"`` for the sink) and ``to_text`` (the machine in the same format).

    >>> rm = parse_reward_machine(EXAMPLE)
    >>> rm.state_key(1)[1], rm.state_key(2)[1], rm.names
    (1, 'terminal', (0, 1, 'terminal'))
    """

    names: tuple[int | str, ...]
    initial: int
    transitions: tuple[tuple[tuple[int, tuple[tuple[Literal, ...], ...], float], ...], ...]
    source: str = "<reward machine>"
    digest: str = ""
    fall_off: str = "zero"
    terminal: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        terminal = np.zeros(len(self.names), dtype=bool)
        terminal[-1] = True
        terminal.setflags(write=False)
        object.__setattr__(self, "terminal", terminal)

    @property
    def num_states(self) -> int:
        """Non-terminal states plus the sink.

        >>> parse_reward_machine(EXAMPLE).num_states
        3
        """
        return len(self.names)

    @property
    def sink(self) -> int:
        """The index of the terminal sink (the last state).

        >>> parse_reward_machine(EXAMPLE).sink
        2
        """
        return len(self.names) - 1

    @property
    def propositions(self) -> tuple[str, ...]:
        """The propositions its conditions mention, sorted.

        >>> parse_reward_machine(EXAMPLE).propositions
        ('f', 'g', 'n')
        """
        names = {lit[0] for row in self.transitions for _, dnf, _ in row for clause in dnf for lit in clause}
        return tuple(sorted(n for n in names if n is not None))

    def _check_state(self, q: int) -> int:
        if isinstance(q, bool) or not isinstance(q, (int, np.integer)) or not 0 <= int(q) < self.num_states:
            raise RewardMachineError(f"expected a state in 0..{self.num_states - 1}, got {q!r}")
        return int(q)

    def step(self, q: int, letter: Iterable[str] | str) -> tuple[int, float, bool]:
        """``(q', reward, done)`` after reading ``letter`` in state ``q``; the sink is absorbing.

        >>> rm = parse_reward_machine(EXAMPLE)
        >>> rm.step(rm.sink, {"g"})
        (2, 0.0, True)
        """
        q = self._check_state(q)
        if q == self.sink:
            return q, 0.0, True
        props = letter_set(letter)
        for target, dnf, reward in self.transitions[q]:
            if holds(dnf, props):
                return target, reward, target == self.sink
        if self.fall_off == "reward_machines":  # its code: the reward of the transition into -1
            for target, _dnf, reward in self.transitions[q]:
                if target == self.sink:
                    return self.sink, reward, True
        return self.sink, 0.0, True

    def tables(self, letters: Sequence[Iterable[str] | str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense ``(next_state int32, reward float64, done bool)`` tables of shape (U, len(letters)).

        >>> delta, reward, done = parse_reward_machine(EXAMPLE).tables([set(), {"f"}, {"g"}])
        >>> delta.tolist(), reward.tolist(), done[1].tolist()
        ([[0, 1, 0], [1, 1, 2], [2, 2, 2]], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]], [False, False, True])
        """
        cols = [letter_set(x) for x in trace_letters(letters)]
        shape = (self.num_states, len(cols))
        delta = np.empty(shape, dtype=np.int32)
        reward = np.zeros(shape, dtype=np.float64)
        for q in range(self.num_states):
            for j, letter in enumerate(cols):
                delta[q, j], reward[q, j], _ = self.step(q, letter)
        done = np.ascontiguousarray(self.terminal[:, None] | (delta == self.sink))
        return delta, reward, done

    def state_key(self, q: int) -> tuple[str, int | str]:
        """A hashable identity of state ``q``: ``(digest, number in the file)``, or ``(digest, "terminal")``.

        Two machines with the same transitions (same digest) share their state keys.

        >>> a, b = parse_reward_machine(EXAMPLE), parse_reward_machine(EXAMPLE + "# a comment\\n")
        >>> a.state_key(0) == b.state_key(0) != a.state_key(1)
        True
        """
        return (self.digest, self.names[self._check_state(q)])

    def episode_reward(self, trace: Iterable[Iterable[str] | str]) -> float:
        """Total reward of a trace, stopping when the sink is entered.

        >>> parse_reward_machine(EXAMPLE).episode_reward([set(), {"f"}, {"g"}, {"g"}])
        1.0
        """
        return total_reward(self, trace)

    def to_text(self) -> str:
        """The machine in reward_machines' format (parses back to equal tables).

        >>> print(parse_reward_machine(EXAMPLE).to_text(), end="")
        0 # initial state
        [2] # terminal state
        (0,0,'!f&!n',ConstantRewardFunction(0))
        (0,1,'f&!n',ConstantRewardFunction(0))
        (1,1,'!g&!n',ConstantRewardFunction(0))
        (1,2,'g&!n',ConstantRewardFunction(1))
        """
        numbers = [n for n in self.names[:-1] if isinstance(n, int)]
        sink = max(numbers, default=-1) + 1
        label = {i: (sink if i == self.sink else self.names[i]) for i in range(self.num_states)}
        into_sink = self.initial == self.sink or any(t == self.sink for row in self.transitions for t, _, _ in row)
        lines = [f"{label[self.initial]} # initial state", f"[{sink if into_sink else ''}] # terminal state"]
        for q, row in enumerate(self.transitions):
            for target, dnf, reward in row:
                r = int(reward) if float(reward).is_integer() else repr(float(reward))
                lines.append(f"({label[q]},{label[target]},'{dnf_text(dnf)}',ConstantRewardFunction({r}))")
        return "\n".join(lines) + "\n"


def _digest(names: tuple[int | str, ...], initial: int, transitions: tuple) -> str:
    body = repr((names, initial, [[(t, dnf_text(d), float(r)) for t, d, r in row] for row in transitions]))
    return hashlib.sha256(body.encode()).hexdigest()[:16]


FALL_OFF = ("zero", "reward_machines")


def parse_reward_machine(text: str, source: str = "<reward machine>", *, fall_off: str = "zero") -> ImportedRewardMachine:
    """Parse a reward machine in reward_machines' text format; errors name ``source:line:col``.

    ``fall_off``: the reward when no transition holds, ``"zero"`` (the intended meaning)
    or ``"reward_machines"`` (its code's: the reward of the state's transition into a
    terminal state, if any).

    >>> rm = parse_reward_machine(EXAMPLE, fall_off="reward_machines")
    >>> rm.step(1, {"n"}), parse_reward_machine(EXAMPLE).step(1, {"n"})
    ((2, 1.0, True), (2, 0.0, True))

    >>> parse_reward_machine("0\\n[1]\\n(0,1,'a',RewardControl())\\n", source="t.txt")
    Traceback (most recent call last):
    ...
    automata.errors.RewardMachineError: expected a reward (a number or ConstantRewardFunction(number)), got 'RewardControl' at t.txt:3:10
    """
    if not isinstance(text, str):
        raise RewardMachineError(f"expected the text of a reward machine, got {type(text).__name__}")
    if fall_off not in FALL_OFF:
        raise RewardMachineError(f"expected fall_off 'zero' or 'reward_machines', got {fall_off!r}")
    lines = content_lines(text, source)
    if len(lines) < 2:
        missing = "the initial state" if not lines else "the list of terminal states"
        raise RewardMachineError(f"expected {missing}, got the end of the file at {source}:{(lines[-1][0] + 1) if lines else 1}:1")
    (_, l0, w0), (_, l1, w1) = lines[0], lines[1]
    cur = Cursor(tokens(l0, w0), w0, len(l0) + 1)
    initial_at = cur._at()
    initial = cur.state()
    cur.done()
    cur = Cursor(tokens(l1, w1), w1, len(l1) + 1)
    cur.expect("punct", "'[' (the list of terminal states)", "[")
    terminal: set[int] = set()
    terminal_at: dict[int, str] = {}
    while True:
        tok = cur.peek()
        if tok is not None and tok.text == "]":
            cur.i += 1
            break
        at = cur._at()
        t = cur.state()
        terminal.add(t)
        terminal_at.setdefault(t, at)
        tok = cur.peek()
        if tok is not None and tok.text == ",":
            cur.i += 1
            continue
        cur.expect("punct", "',' or ']'", "]")
        break
    cur.done()
    # (u1, u2, 'dnf', reward) lines
    order: dict[int, dict[int | str, tuple[tuple[tuple[Literal, ...], ...], float]]] = {}
    condition_at: dict[tuple[int, int | str], str] = {}
    states: set[int] = set()              # a set: parsing stays linear in the file
    target_at: dict[int, str] = {}        # where a state first appears as a target
    entered: set[int] = set()             # terminal states some transition enters

    def add(u: int | str) -> None:
        if u != "terminal":
            states.add(u)  # type: ignore[arg-type]

    for _number, line, where in lines[2:]:
        cur = Cursor(tokens(line, where), where, len(line) + 1)
        cur.expect("punct", "'(' (a transition (u1, u2, 'dnf', reward))", "(")
        u1 = cur.state()
        cur.expect("punct", "','", ",")
        u2_at = cur._at()
        u2 = cur.state()
        cur.expect("punct", "','", ",")
        tok = cur.expect("string", "a quoted condition such as 'a&!b'")
        dnf = parse_dnf(tok.text[1:-1], where, tok.col + 1)
        dnf_at = f"{where}:{tok.col}"
        cur.expect("punct", "','", ",")
        tok = cur.peek()
        if tok is not None and tok.kind == "number":
            reward = cur.number()
        elif tok is not None and tok.text == "ConstantRewardFunction":
            cur.i += 1
            cur.expect("punct", "'('", "(")
            reward = cur.number()
            cur.expect("punct", "')'", ")")
        else:
            raise RewardMachineError(
                f"expected a reward (a number or ConstantRewardFunction(number)), got {cur._got()} at {cur._at()}"
            )
        cur.expect("punct", "')'", ")")
        cur.done()
        if u1 in terminal:
            continue  # as reward_machines: no transition leaves a terminal state
        target: int | str = "terminal" if u2 in terminal else u2
        if u2 in terminal:
            entered.add(u2)
        else:
            target_at.setdefault(u2, u2_at)
        add(u1)
        add(target)
        # a repeated (u1, u2) keeps its first place and takes the last condition and reward, as in reward_machines
        order.setdefault(u1, {})[target] = (dnf, reward)
        condition_at[(u1, target)] = dnf_at
    _check_machine(initial, initial_at, terminal, terminal_at, entered, order, target_at, condition_at)
    if initial not in terminal:
        add(initial)
    names: tuple[int | str, ...] = (*sorted(states), "terminal")  # type: ignore[type-var]
    index = {name: i for i, name in enumerate(names)}
    transitions = tuple(
        tuple((index[t], dnf, float(r)) for t, (dnf, r) in order.get(name, {}).items())  # type: ignore[arg-type]
        for name in names[:-1]
    )
    start = index["terminal"] if initial in terminal else index[initial]
    return ImportedRewardMachine(names, start, transitions, source,
                                 _digest(names, start, transitions) + ("" if fall_off == "zero" else "-rm"), fall_off)


def _ambiguity(a: tuple[tuple[Literal, ...], ...], b: tuple[tuple[Literal, ...], ...]) -> frozenset[str] | None:
    """A letter of at most one true proposition on which both DNFs hold, or ``None``.

    >>> _ambiguity(((("a", True, False),),), ((("a", True, False), ("b", True, True)),))
    frozenset({'a'})
    >>> _ambiguity(((("a", True, False),),), ((("d", True, False),),)) is None     # only on {a, d}
    True
    """
    for ca in a:
        for cb in b:
            want: dict[str, bool] = {}
            ok = True
            for name, value, negated in (*ca, *cb):
                truth = value != negated
                if name is None:
                    ok = ok and truth
                elif want.setdefault(name, truth) != truth:
                    ok = False
                if not ok:
                    break
            true = frozenset(n for n, t in want.items() if t)
            if ok and len(true) <= 1:
                return true
    return None


def _check_machine(initial: int, initial_at: str, terminal: set[int], terminal_at: dict[int, str], entered: set[int],
                   order: dict, target_at: dict[int, str], condition_at: dict) -> None:
    """What a machine must be to mean anything: transitions out of the initial state, into every
    terminal state, out of every state a transition enters, and no two transitions of a state
    holding on a letter of at most one proposition (where two or more hold at once, the
    first in the file is taken, as reward_machines does)."""
    if initial not in terminal and initial not in order:
        raise RewardMachineError(f"expected transitions out of the initial state {initial}, got none at {initial_at}")
    for t, at in terminal_at.items():
        if t not in entered and t != initial:
            raise RewardMachineError(f"expected a transition into the terminal state {t}, got none at {at}")
    for u, at in target_at.items():
        if u not in order:
            raise RewardMachineError(f"expected transitions out of state {u} (a transition enters it), got none at {at}")
    for u, row in order.items():
        items = list(row.items())
        for i, (t1, (d1, _)) in enumerate(items):
            for t2, (d2, _) in items[i + 1:]:
                # where both hold only when two propositions hold at once, the first in the file is taken
                # (the format's order, the Craft files' own); on a letter of at most one they are ambiguous
                letter = _ambiguity(d1, d2)
                if letter is not None:
                    shown = "{" + ", ".join(sorted(letter)) + "}"
                    raise RewardMachineError(
                        f"expected at most one transition of state {u} to hold on any letter, got '{dnf_text(d1)}' "
                        f"(to {t1}) and '{dnf_text(d2)}' (to {t2}) both holding on {shown} at {condition_at[(u, t2)]}")


def load_reward_machine(path: str | Path, *, fall_off: str = "zero") -> ImportedRewardMachine:
    """Read and parse a reward-machine file (UTF-8); errors name the path.

    >>> load_reward_machine("/nonexistent/t1.txt")
    Traceback (most recent call last):
    ...
    automata.errors.RewardMachineError: expected a readable file, got No such file or directory at /nonexistent/t1.txt:1:1
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise RewardMachineError(f"expected a readable file, got {exc.strerror or exc} at {path}:1:1") from None
    except UnicodeDecodeError:
        raise RewardMachineError(f"expected UTF-8 text, got undecodable bytes at {path}:1:1") from None
    return parse_reward_machine(text, source=str(path), fall_off=fall_off)


__all__ = ["ImportedRewardMachine", "parse_reward_machine", "load_reward_machine", "EXAMPLE", "FALL_OFF"]
