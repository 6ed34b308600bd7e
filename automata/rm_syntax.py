"""The pieces of reward_machines' text format: tokens, the quoted label conditions (a DNF), lines.

Parsed by a small tokenizer, never evaluated: :mod:`automata.rm_text` reads a whole file
with these; every error names ``source:line:col``.

>>> dnf = parse_dnf("a&!b|c", "rm.txt:3", 7)
>>> dnf_text(dnf), holds(dnf, frozenset({"a"})), holds(dnf, frozenset({"a", "b"}))
('a&!b|c', True, False)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from automata.errors import RewardMachineError

__all__ = ["Cursor", "Literal", "content_lines", "dnf_text", "holds", "parse_dnf", "tokens"]

_TOKEN = re.compile(
    r"""(?P<space>[ \t\r]+)
      | (?P<number>[+-]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
      | (?P<string>'[^'\n]*'|"[^"\n]*")
      | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<punct>[()\[\],])""",
    re.VERBOSE,
)
_PROP = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

#: A literal of a DNF: (proposition or None for a constant, value when true, negated).
Literal = tuple[str | None, bool, bool]


@dataclass(frozen=True)
class _Token:
    kind: str
    text: str
    col: int  # 1-based


def _strip_comment(line: str) -> str:
    quote: str | None = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#":
            return line[:i]
    return line


def tokens(line: str, where: str) -> list[_Token]:
    """The tokens of one line (spaces dropped): numbers, quoted strings, names, punctuation.

    >>> [(t.kind, t.text) for t in tokens("(0, 1, 'a')", "rm.txt:2")]
    [('punct', '('), ('number', '0'), ('punct', ','), ('number', '1'), ('punct', ','), ('string', "'a'"), ('punct', ')')]
    >>> tokens("(0; 1)", "rm.txt:2")
    Traceback (most recent call last):
    ...
    automata.errors.RewardMachineError: expected a number, a quoted condition, a name or ( ) [ ] ,, got ';' at rm.txt:2:3
    """
    out: list[_Token] = []
    pos = 0
    while pos < len(line):
        m = _TOKEN.match(line, pos)
        if m is None:
            raise RewardMachineError(f"expected a number, a quoted condition, a name or ( ) [ ] ,, got {line[pos]!r} at {where}:{pos + 1}")
        if m.lastgroup != "space":
            out.append(_Token(m.lastgroup or "", m.group(), pos + 1))
        pos = m.end()
    return out


class Cursor:
    """Tokens of one line, consumed left to right, with file:line:col errors.

    >>> c = Cursor(tokens("(0, x)", "rm.txt:4"), "rm.txt:4", 7)
    >>> c.expect("punct", "(", "(").text, c.state(), c.expect("punct", ",").text
    ('(', 0, ',')
    >>> c.state()
    Traceback (most recent call last):
    ...
    automata.errors.RewardMachineError: expected a state (an integer), got 'x' at rm.txt:4:5
    """

    def __init__(self, tokens: list[_Token], where: str, end_col: int) -> None:
        self.tokens, self.where, self.end_col, self.i = tokens, where, end_col, 0

    def _at(self) -> str:
        col = self.tokens[self.i].col if self.i < len(self.tokens) else self.end_col
        return f"{self.where}:{col}"

    def _got(self) -> str:
        return repr(self.tokens[self.i].text) if self.i < len(self.tokens) else "the end of the line"

    def peek(self) -> _Token | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def expect(self, kind: str, what: str, text: str | None = None) -> _Token:
        tok = self.peek()
        if tok is None or tok.kind != kind or (text is not None and tok.text != text):
            raise RewardMachineError(f"expected {what}, got {self._got()} at {self._at()}")
        self.i += 1
        return tok

    def state(self) -> int:
        tok = self.peek()
        if tok is None or tok.kind != "number" or not re.fullmatch(r"[+-]?\d+", tok.text):
            raise RewardMachineError(f"expected a state (an integer), got {self._got()} at {self._at()}")
        self.i += 1
        return int(tok.text)

    def number(self) -> float:
        tok = self.expect("number", "a number")
        value = float(tok.text)
        if not math.isfinite(value):
            raise RewardMachineError(f"expected a finite number, got {tok.text!r} at {self.where}:{tok.col}")
        return value

    def done(self) -> None:
        if self.peek() is not None:
            raise RewardMachineError(f"expected the end of the line, got {self._got()} at {self._at()}")


def parse_dnf(text: str, where: str, col: int) -> tuple[tuple[Literal, ...], ...]:
    """``a&!b|c`` as a tuple of conjunctions of literals; ``col`` is the column of ``text[0]``.

    >>> parse_dnf("a&!b", "rm.txt:3", 9)
    ((('a', True, False), ('b', True, True)),)
    >>> parse_dnf("a&2", "rm.txt:3", 9)
    Traceback (most recent call last):
    ...
    automata.errors.RewardMachineError: expected a literal (a proposition, !proposition, True or False), got '2' at rm.txt:3:11
    """
    clauses: list[tuple[Literal, ...]] = []
    offset = 0
    for clause in text.split("|"):
        literals: list[Literal] = []
        start = offset
        for raw in clause.split("&"):
            name = raw.strip()
            at = f"{where}:{col + start + (len(raw) - len(raw.lstrip()))}"
            negated = False
            while name.startswith("!"):
                negated = not negated
                name = name[1:].strip()
            if name in ("True", "False"):
                literals.append((None, name == "True", negated))
            elif _PROP.match(name):
                literals.append((name, True, negated))
            else:
                raise RewardMachineError(
                    f"expected a literal (a proposition, !proposition, True or False), got {raw.strip()!r} at {at}"
                )
            start += len(raw) + 1
        clauses.append(tuple(literals))
        offset += len(clause) + 1
    return tuple(clauses)


def holds(dnf: tuple[tuple[Literal, ...], ...], letter: frozenset[str]) -> bool:
    """Whether the letter (the propositions that are true) satisfies the DNF.

    >>> holds(parse_dnf("!a|True&b", "x", 1), frozenset({"a"})), holds(parse_dnf("False", "x", 1), frozenset())
    (False, False)
    """
    for clause in dnf:
        if all((value if name is None else name in letter) != negated for name, value, negated in clause):
            return True
    return False


def dnf_text(dnf: tuple[tuple[Literal, ...], ...]) -> str:
    """The DNF written back in the file's syntax.

    >>> dnf_text(parse_dnf(" a & !b | True ", "x", 1))
    'a&!b|True'
    """

    def lit(name: str | None, value: bool, negated: bool) -> str:
        base = name if name is not None else ("True" if value else "False")
        return ("!" if negated else "") + base
    return "|".join("&".join(lit(*x) for x in clause) for clause in dnf)


def content_lines(text: str, source: str) -> list[tuple[int, str, str]]:
    """(line number, text without comment, ``source:line``) of each non-blank line.

    >>> content_lines("0 # start\\n\\n[2]\\n", "rm.txt")
    [(1, '0', 'rm.txt:1'), (3, '[2]', 'rm.txt:3')]
    """
    out = []
    for number, raw in enumerate(text.removeprefix("\ufeff").replace("\r\n", "\n").split("\n"), start=1):
        line = _strip_comment(raw).rstrip()
        if line.strip():
            out.append((number, line, f"{source}:{number}"))
    return out
