"""DFAs: residuals (property 2), renaming (property 5), minimality, canonicity, limits, exports."""

from __future__ import annotations

import re

import numpy as np
import pytest
import spot
from hypothesis import given, settings

import automata
from automata.compiler import DEFAULT_MAX_STATES
from tests.automata.helpers import all_letters, count, equivalent_states, scaled
from tests.automata.semantics import holds
from tests.strategies import (
    automata_equivalent_pairs,
    automata_formulas,
    automata_renamings,
    automata_trace_batches,
)

FOOD = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"


# ---- property 2: residuals ----------------------------------------------------------------


@settings(max_examples=scaled(120))
@given(
    f=automata_formulas(),
    prefixes=automata_trace_batches(3, min_size=0, max_size=5),
    suffixes=automata_trace_batches(6, max_size=5),
)
def test_residuals_are_the_progressions(f, prefixes, suffixes):
    """2. residual(step*(q0, u)) ~ progress*(f, u); DFA(progress*(f, u)) accepts what the DFA does from there."""
    dfa = automata.compile_dfa(f)
    for u in prefixes:
        q = dfa.run(u)
        progressed = automata.progress_trace(f, u)
        residual = dfa.residual(q)
        d_prog, d_res = automata.compile_dfa(progressed), automata.compile_dfa(residual)
        assert equivalent_states(d_prog, d_prog.initial, dfa, q), (str(f), u, str(progressed))
        assert equivalent_states(d_res, d_res.initial, dfa, q), (str(f), u, str(residual))
        assert dfa.residual_key(q) == d_prog.residual_key(d_prog.initial) == d_res.residual_key(d_res.initial)
        assert automata.accepts_empty(residual) == dfa.is_accepting(q)
        for v in suffixes:
            expected = holds(f, u + v)
            assert d_prog.accepts(v) == expected == bool(dfa.accepting[dfa.run(v, q)]), (str(f), u, v)
            assert d_res.accepts(v) == expected
        count("residual_suffix", dfa, len(suffixes))


def test_residual_special_states_and_lpopl_sharing():
    dfa = automata.compile_dfa("F(a & F b) & G !c")
    accepted = dfa.run([{"a"}, {"b"}])
    dead = dfa.run([{"c"}])
    assert dfa.is_accepting(accepted) and not dfa.is_dead(accepted)
    assert str(dfa.residual(accepted)) == "G!c"
    assert dfa.is_dead(dead) and dfa.residual(dead) == spot.formula.ff()
    one = automata.compile_dfa("F(a & F b)")
    assert one.residual(one.run([{"a", "b"}])) == spot.formula.tt()
    # LPOPL's example: F(a & F b) and F(c & F b) share the subtask F b
    other = automata.compile_dfa("F(c & F b)")
    qa, qc = one.step(0, {"a"}), other.step(0, {"c"})
    assert str(one.residual(qa)) == str(other.residual(qc)) == "Fb"
    assert one.residual_key(qa) == other.residual_key(qc) == automata.compile_dfa("F b").residual_key(0)
    assert one.residual_key(0) != other.residual_key(0)


@settings(max_examples=scaled(80))
@given(f=automata_formulas(max_leaves=6), g=automata_formulas(max_leaves=6))
def test_equal_keys_iff_equivalent_states(f, g):
    """residual_key is exact: equal keys <=> same language (checked by an independent product walk)."""
    d1, d2 = automata.compile_dfa(f), automata.compile_dfa(g)
    for p in range(d1.num_states):
        for q in range(d2.num_states):
            assert (d1.residual_key(p) == d2.residual_key(q)) == equivalent_states(d1, p, d2, q), (
                str(f), p, str(g), q)


# ---- property 5: renaming -----------------------------------------------------------------


@settings(max_examples=scaled(150))
@given(f=automata_formulas(), sigma=automata_renamings())
def test_renaming_gives_the_same_dfa_under_sigma(f, sigma):
    """5. compile_dfa(f[sigma]) is the DFA of f with sigma applied to its letters."""
    d1 = automata.compile_dfa(f)
    d2 = automata.compile_dfa(automata.rename(f, sigma))
    assert d1.num_states == d2.num_states
    assert d2.propositions == tuple(sorted(sigma[p] for p in d1.propositions))
    letters = all_letters(d1.propositions)
    phi = {d1.initial: d2.initial}
    todo = [d1.initial]
    while todo:
        q = todo.pop()
        assert d1.is_accepting(q) == d2.is_accepting(phi[q])
        assert d1.is_dead(q) == d2.is_dead(phi[q])
        for letter in letters:
            t1, t2 = d1.step(q, letter), d2.step(phi[q], {sigma[p] for p in letter})
            if t1 in phi:
                assert phi[t1] == t2
            else:
                phi[t1] = t2
                todo.append(t1)
    assert sorted(phi.values()) == list(range(d2.num_states))  # a bijection: same states
    order = [sigma[p] for p in d1.propositions]
    if order == sorted(order):  # order-preserving renaming: identical numbering and tables
        assert np.array_equal(d1.delta, d2.delta) and np.array_equal(d1.accepting, d2.accepting)


# ---- minimality and canonical numbering -----------------------------------------------------


def _distinguishable(dfa) -> np.ndarray:
    """Table-filling algorithm (independent of the package's Moore refinement)."""
    marked = dfa.accepting[:, None] != dfa.accepting[None, :]
    while True:
        grown = marked.copy()
        for column in range(dfa.num_letters):
            t = dfa.delta[:, column]
            grown |= marked[t[:, None], t[None, :]]
        if (grown == marked).all():
            return marked
        marked = grown


@settings(max_examples=scaled(200))
@given(f=automata_formulas(max_leaves=10))
def test_dfa_is_complete_minimal_and_bfs_numbered(f):
    dfa = automata.compile_dfa(f)
    n = dfa.num_states
    assert dfa.delta.shape == (n, 1 << len(dfa.propositions)) and dfa.delta.dtype == np.int32
    assert ((dfa.delta >= 0) & (dfa.delta < n)).all()
    marked = _distinguishable(dfa)
    assert marked[~np.eye(n, dtype=bool)].all()  # every two states are distinguishable
    order, queue = [dfa.initial], [dfa.initial]
    for q in queue:  # BFS, letters in index order, gives the numbering 0..n-1
        for t in dfa.delta[q].tolist():
            if t not in order:
                order.append(t)
                queue.append(t)
    assert order == list(range(n))
    assert dfa.dead.sum() <= 1
    assert dfa.is_accepting(dfa.initial) == automata.accepts_empty(f)


@settings(max_examples=scaled(150))
@given(pair=automata_equivalent_pairs(max_leaves=10))
def test_equal_languages_give_identical_tables(pair):
    """Canonical: language-preserving rewrites (same propositions) give the very same DFA."""
    f, g = pair
    assert automata.propositions(f), str(f)  # the strategy always has a proposition to rewrite with
    d1, d2 = automata.compile_dfa(f), automata.compile_dfa(g)
    assert d1.propositions == d2.propositions
    assert np.array_equal(d1.delta, d2.delta) and np.array_equal(d1.accepting, d2.accepting), (str(f), str(g))


# ---- the paper's task, caching, API details -----------------------------------------------


def test_food_task_has_seven_states():
    dfa = automata.compile_dfa(FOOD)
    assert dfa.num_states == 7 and not dfa.dead.any()
    assert dfa.accepting.tolist() == [False] * 6 + [True]
    steps = ["kitchen_cabinet", "cooking_pot", "seasoning", "fridge", "chicken", "stove"]
    q = dfa.initial
    for i, name in enumerate(steps):
        assert dfa.step(q, set()) == q and dfa.step(q, {"sofa"}) == q
        q = dfa.step(q, {name})
        assert q == i + 1
    assert str(dfa.residual(5)) == "Fstove"
    assert dfa.accepts([set(), *({s} for s in steps)])
    assert not dfa.accepts([{s} for s in reversed(steps)])


def test_cache_by_canonical_string():
    automata.clear_cache()
    d1 = automata.compile_dfa("F(a & F b)")
    assert automata.compile_dfa(spot.formula("F(a & F(b))")) is d1
    assert automata.cache_size() == 1
    assert automata.compile_dfa("F(a & F b)", max_states=50) is not d1  # the limits are part of the key


def test_cache_is_an_lru_over_distinct_formulas(monkeypatch):
    import automata.cache as cache_module

    monkeypatch.setattr(cache_module, "DEFAULT_CACHE_SIZE", 2)
    automata.clear_cache()
    fa, fb = automata.compile_dfa("F a"), automata.compile_dfa("F b")
    assert automata.compile_dfa("F a") is fa  # a hit on the very same text refreshes "F a" ...
    automata.compile_dfa("F c")  # ... so the least recently used, "F b", is the one evicted
    assert automata.cache_size() == 2
    assert automata.compile_dfa("F a") is fa and automata.compile_dfa("F b") is not fb
    # spellings of one formula count once: three texts of F d, then F e, keep both formulas
    automata.clear_cache()
    fd = automata.compile_dfa("F d")
    assert automata.compile_dfa("F(d)") is fd and automata.compile_dfa("F ( d )") is fd
    fe = automata.compile_dfa("F e")
    assert automata.cache_size() == 2
    assert automata.compile_dfa("F(d)") is fd and automata.compile_dfa("F e") is fe
    # evicting a formula forgets its spellings too
    automata.compile_dfa("F f")
    automata.compile_dfa("F g")
    assert not any(key[0] in ("F d", "F(d)", "F ( d )") for key in cache_module._SPELLINGS)
    assert automata.compile_dfa("F(d)") is not fd


def test_cache_remembers_a_bounded_number_of_spellings(monkeypatch):
    import automata.cache as cache_module

    automata.clear_cache()
    texts = ["F a" + " " * i for i in range(cache_module.MAX_SPELLINGS + 5)]
    first = automata.compile_dfa(texts[0])
    assert all(automata.compile_dfa(t) is first for t in texts)
    assert len(cache_module._SPELLINGS) == cache_module.MAX_SPELLINGS
    assert automata.compile_dfa(texts[0]) is first  # a forgotten spelling still finds the DFA by parsing


def test_cache_with_alphabet_still_validates():
    automata.compile_dfa("F a")
    with pytest.raises(automata.FormulaError, match=re.escape(
            "expected the known propositions to be lowercase identifiers, got 'Bad'")):
        automata.compile_dfa("F a", alphabet=["a", "Bad"])


def test_nonsink_accepting_flags_vacuous_weak_next():
    """Under "over at first acceptance", F(a & X b) is done at a: X b is vacuous on a last position."""
    weak, strong = automata.compile_dfa("F(a & X b)"), automata.compile_dfa("F(a & X[!] b)")
    q = weak.step(weak.initial, {"a"})
    assert weak.is_accepting(q) and weak.nonsink_accepting() == (q,) and weak.accepting_sinks() == (2,)
    assert not weak.is_accepting(weak.step(q, set()))  # the accepting state can be left
    assert strong.nonsink_accepting() == () and not strong.is_accepting(strong.step(strong.initial, {"a"}))
    assert automata.compile_dfa("G a").nonsink_accepting() == (0,)  # re-entered after {a}: F a & G !b too
    assert automata.compile_dfa("F a & G !b").nonsink_accepting() == (1,)
    assert automata.compile_dfa("!a").nonsink_accepting() == ()  # the initial state: only the empty trace
    assert automata.compile_dfa("F(a & F b)").accepting_sinks() == (2,)
    assert automata.compile_dfa("0").accepting_sinks() == () and automata.compile_dfa("1").accepting_sinks() == (0,)


def _reached_by_a_letter(dfa, letters):
    """States reached by some non-empty trace (a breadth-first walk with DFA.step)."""
    seen = {dfa.step(dfa.initial, x) for x in letters}
    todo = list(seen)
    while todo:
        q = todo.pop()
        for x in letters:
            t = dfa.step(q, x)
            if t not in seen:
                seen.add(t)
                todo.append(t)
    return seen


@settings(max_examples=scaled(150))
@given(f=automata_formulas())
def test_accepting_states_split_into_sinks_and_the_rest(f):
    dfa = automata.compile_dfa(f)
    sinks, rest = dfa.accepting_sinks(), dfa.nonsink_accepting()
    letters = all_letters(dfa.propositions)
    after_a_letter = _reached_by_a_letter(dfa, letters)
    assert sorted(sinks + rest) == [q for q in sorted(after_a_letter) if dfa.is_accepting(q)]
    for q in sinks:
        assert all(dfa.step(q, x) == q for x in letters) and dfa.residual(q).is_tt()
    for q in rest:
        assert any(dfa.step(q, x) != q for x in letters)


def test_table_step_and_letters():
    dfa = automata.compile_dfa("a U (b & X c)")
    letters = [set(), {"a"}, {"b"}, {"a", "b", "c"}, {"c", "zzz"}, "a"]
    table = dfa.table(letters)
    assert table.dtype == np.int32 and table.shape == (dfa.num_states, len(letters))
    for q in range(dfa.num_states):
        assert table[q].tolist() == [dfa.step(q, x) for x in letters]
    assert dfa.letter_index({"c", "zzz"}) == 4 and dfa.letter(4) == {"c"}
    assert dfa.step(0, "a") == dfa.step(0, {"a"})


def test_bad_traces_and_states():
    dfa = automata.compile_dfa("F a")
    for call, arg in ((dfa.run, None), (dfa.run, "ab"), (dfa.table, 3)):
        name = type(arg).__name__
        with pytest.raises(automata.TraceError, match=f"^{re.escape(f'expected a sequence of letters, got {name} {arg!r}')}$"):
            call(arg)
    with pytest.raises(automata.TraceError, match=re.escape("expected a non-empty sequence of letters, got None")):
        dfa.accepts(None)
    for index in (-1, 2, True, "1"):
        with pytest.raises(automata.TraceError, match=f"^{re.escape(f'expected a letter index in 0..1, got {index!r}')}$"):
            dfa.letter(index)
    with pytest.raises(automata.TraceError, match=re.escape("expected a non-empty sequence of letters, got []")):
        dfa.accepts([])
    with pytest.raises(automata.TraceError, match=re.escape("expected a state in 0..1, got 7")):
        dfa.step(7, set())
    with pytest.raises(automata.TraceError, match=re.escape("expected proposition names in a letter, got 3")):
        dfa.step(0, {3})
    with pytest.raises(automata.TraceError, match=re.escape("expected a letter (a set of proposition names), got int")):
        automata.progress("F a", 5)


def test_alphabet_validates_propositions():
    assert automata.compile_dfa("F a", alphabet=["a", "b"]).propositions == ("a",)
    with pytest.raises(automata.FormulaError, match=re.escape("expected one of the known propositions (b), got 'a'")):
        automata.compile_dfa("F a", alphabet=["b"])


def test_limits_name_the_limit():
    chain = " & ".join(f"F p{i}" for i in range(8))  # 2**8 states
    with pytest.raises(automata.AutomatonLimitError,
                       match=r"^expected at most max_states=100 automaton states, got \d+ at "):
        automata.compile_dfa(chain, max_states=100)
    wide = " | ".join(f"p{i}" for i in range(5))
    with pytest.raises(automata.AutomatonLimitError,
                       match=re.escape("expected at most max_propositions=4 propositions, got 5")):
        automata.compile_dfa(wide, max_propositions=4)
    with pytest.raises(automata.AutomatonLimitError,
                       match=r"^expected the automaton construction to finish within timeout=0 s, got .* s at "):
        automata.compile_dfa("F(q & F r)", timeout=0.0)
    assert DEFAULT_MAX_STATES >= 1000


def test_hoa_and_dot_exports_round_trip_through_spot():
    dfa = automata.compile_dfa("a U (b & X[!] c)")
    aut = spot.automaton(dfa.to_hoa())
    assert aut.num_states() == dfa.num_states and spot.is_deterministic(aut)
    for q in range(dfa.num_states):
        assert bool(aut.state_is_accepting(q)) == dfa.is_accepting(q)
    assert dfa.to_dot().startswith("digraph")
    data = dfa.to_dict()
    assert data["num_states"] == dfa.num_states and data["initial"] == 0
    assert len(data["residuals"]) == dfa.num_states and data["residuals"][0] == automata.to_text(dfa.formula)


def test_reward_machine_view():
    rm = automata.reward_machine(FOOD)
    trace = [set(), {"kitchen_cabinet"}, {"cooking_pot"}, {"seasoning"}, {"fridge"}, {"chicken"}, {"stove"}, {"sofa"}]
    rewards, q = [], rm.initial
    for letter in trace:
        q, r, done = rm.step(q, letter)
        rewards.append((r, done))
    assert rewards[-2] == (1.0, True) and rewards[-1] == (0.0, True) and sum(r for r, _ in rewards) == 1.0
    dead = automata.reward_machine("a U b")
    assert dead.step(0, set())[1:] == (0.0, True)
    delta, reward, done = dead.tables(all_letters(("a", "b")))
    assert reward.sum() == 2.0  # {b} and {a, b} from the initial state
    assert done[dead.terminal].all()
    assert automata.reward_machine(automata.compile_dfa("F a")).episode_reward([{"a"}, {"a"}]) == 1.0
    for q in (9, "x"):
        with pytest.raises(automata.TraceError, match=f"^{re.escape(f'expected a state in 0..2, got {q!r}')}$"):
            dead.step(q, set())
    with pytest.raises(automata.TraceError, match=re.escape("expected a sequence of letters, got int 3")):
        dead.episode_reward(3)


@settings(max_examples=scaled(100))
@given(f=automata_formulas(), traces=automata_trace_batches(10))
def test_episode_reward_is_one_iff_some_prefix_satisfies_the_task(f, traces):
    """The reward-machine view against the direct semantics: reward 1 iff a non-empty prefix
    satisfies f (a dead prefix has no satisfying extension, so stopping there loses nothing)."""
    rm = automata.reward_machine(f)
    for w in traces:
        expected = any(holds(f, w[:k]) for k in range(1, len(w) + 1))
        assert rm.episode_reward(w) == float(expected), (str(f), w)
    count("reward", rm.dfa, len(traces))


def test_initial_state_is_not_terminal_by_the_empty_trace():
    """G !c and !a accept the empty trace, which no episode has: the first letter decides."""
    for task, good, bad in (("G !c", set(), {"c"}), ("!a", set(), {"a"})):
        rm = automata.reward_machine(task)
        assert rm.dfa.is_accepting(rm.initial) and not rm.terminal[rm.initial]
        assert rm.step(rm.initial, good)[1:] == (1.0, True) and rm.step(rm.initial, bad)[1:] == (0.0, True)
        _, reward, done = rm.tables([good, bad])
        assert reward[rm.initial].tolist() == [1.0, 0.0] and done[rm.initial].all()


def test_reward_machine_of_a_dfa_rejects_compile_options():
    dfa = automata.compile_dfa("F a")
    assert automata.reward_machine(dfa).dfa is dfa
    with pytest.raises(automata.OptionError, match="^" + re.escape(
            "expected no compile options with an already compiled DFA, got max_states, timeout") + "$"):
        automata.reward_machine(dfa, timeout=1.0, max_states=5)
    assert automata.reward_machine("F a", max_states=5).num_states == 2  # options do apply to formulas


@settings(max_examples=scaled(150))
@given(f=automata_formulas(max_leaves=10))
def test_two_spot_routes_give_the_same_canonical_dfa(f):
    """Differential: our reading of the !alive continuations == spot.to_finite (high, deterministic)."""
    fast = automata.compile_dfa(f, route="alive")
    reference = automata.compile_dfa(f, route="to_finite")
    assert fast.propositions == reference.propositions
    assert np.array_equal(fast.delta, reference.delta), str(f)
    assert np.array_equal(fast.accepting, reference.accepting), str(f)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"route": "mona"}, "expected a route in ('alive', 'to_finite'), got 'mona'"),
        ({"route": ["alive"]}, "expected a route in ('alive', 'to_finite'), got ['alive']"),
        ({"max_states": "10"}, "expected max_states an integer >= 1, got '10'"),
        ({"max_states": 0}, "expected max_states an integer >= 1, got 0"),
        ({"max_states": True}, "expected max_states an integer >= 1, got True"),
        ({"timeout": "1"}, "expected timeout to be a non-negative number of seconds, got '1'"),
        ({"timeout": -1.0}, "expected timeout to be a non-negative number of seconds, got -1.0"),
        ({"timeout": float("nan")}, "expected timeout to be a non-negative number of seconds, got nan"),
        ({"max_propositions": 2.5}, "expected max_propositions an integer >= 0, got 2.5"),
    ],
)
def test_bad_options_raise_option_error(options, message):
    automata.compile_dfa("F a")  # a cached formula is no way around the checks
    with pytest.raises(automata.OptionError, match=f"^{re.escape(message)}$"):
        automata.compile_dfa("F a", **options)


def test_numpy_integers_are_valid_options():
    assert automata.compile_dfa("F a", max_states=np.int64(10), timeout=np.float64(5)).num_states == 2


def test_timeout_stops_spot_itself():
    slow = " & ".join(f"(p{i} U q{i})" for i in range(5)) + " | " + " & ".join(f"G F r{i}" for i in range(5))
    with pytest.raises(automata.AutomatonLimitError,
                       match=r"^expected the automaton construction to finish within timeout=0.3 s, got no result "
                             r"from Spot after .* s at Spot translation$"):
        automata.compile_dfa(slow, timeout=0.3)  # Spot alone needs seconds here


def test_guarded_translation_gives_the_same_dfa(monkeypatch):
    import automata.translate as translate_module

    f = "F(a & X[!](b U c)) | G(a -> X !b)"
    automata.clear_cache()
    direct = automata.compile_dfa(f)
    automata.clear_cache()
    monkeypatch.setattr(translate_module, "GUARD_SIZE", 1)
    for route in translate_module.ROUTES:
        guarded = automata.compile_dfa(f, route=route)
        assert guarded is not direct
        assert np.array_equal(guarded.delta, direct.delta) and np.array_equal(guarded.accepting, direct.accepting)


def test_formulas_and_dfas_pickle():
    import pickle

    f = automata.parse("F(a & X[!](b W !c))")
    assert pickle.loads(pickle.dumps(f)) == f
    dfa = automata.compile_dfa(f)
    copy = pickle.loads(pickle.dumps(dfa))
    assert copy.formula == f and np.array_equal(copy.delta, dfa.delta) and not copy.delta.flags.writeable
    assert [copy.residual_key(q) for q in range(copy.num_states)] == [dfa.residual_key(q) for q in range(dfa.num_states)]
    assert copy.shortest_trace(dfa.num_states - 1) == dfa.shortest_trace(dfa.num_states - 1)
