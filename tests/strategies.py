"""Every hypothesis strategy of the test suite lives here, one section per layer.

Formulas are built as abstract syntax trees with ``st.recursive``; maps as grids.
"""

from __future__ import annotations

from hypothesis import assume
from hypothesis import strategies as st  # noqa: F401

# ---- automata: formula ASTs and traces ------------------------------------------------

import spot  # noqa: E402

AUTOMATA_PROPS = ("a", "b", "c")
_AUTOMATA_UNARY = ("!", "X", "X[!]", "F", "G")
_AUTOMATA_BINARY = ("&", "|", "->", "<->", "xor", "U", "R", "W", "M")
_AUTOMATA_STRONG_X = spot.formula("X[!]a").kind()


def _automata_unop(op: str, f: spot.formula) -> spot.formula:
    kinds = {"!": spot.op_Not, "X": spot.op_X, "X[!]": _AUTOMATA_STRONG_X, "F": spot.op_F, "G": spot.op_G}
    return spot.formula.unop(kinds[op], f)


def _automata_binop(op: str, f: spot.formula, g: spot.formula) -> spot.formula:
    if op == "&":
        return spot.formula.And([f, g])
    if op == "|":
        return spot.formula.Or([f, g])
    kinds = {"->": spot.op_Implies, "<->": spot.op_Equiv, "xor": spot.op_Xor, "U": spot.op_U,
             "R": spot.op_R, "W": spot.op_W, "M": spot.op_M}
    return spot.formula.binop(kinds[op], f, g)


#: Each proposition is this many times likelier as a leaf than each constant (1, 0):
#: constants stay present but rare (2 of 26 leaves over three propositions), because
#: Spot's constructors absorb them upwards (``a | 1`` is ``1``, ``F 1`` is ``1``).
AUTOMATA_PROP_WEIGHT = 8


def automata_formulas(props: tuple[str, ...] = AUTOMATA_PROPS, max_leaves: int = 8) -> st.SearchStrategy:
    """Random LTL formula ASTs over ``props`` with every operator of Spot's LTLf (st.recursive).

    Leaves are propositions, and rarely the constants ``1``/``0`` (see ``AUTOMATA_PROP_WEIGHT``).
    """
    leaves = st.sampled_from(
        [spot.formula.ap(p) for p in props] * AUTOMATA_PROP_WEIGHT + [spot.formula.tt(), spot.formula.ff()]
    )

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            st.tuples(st.sampled_from(_AUTOMATA_UNARY), children).map(lambda t: _automata_unop(*t)),
            st.tuples(st.sampled_from(_AUTOMATA_BINARY), children, children).map(lambda t: _automata_binop(*t)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def automata_cosafe_formulas(props: tuple[str, ...] = AUTOMATA_PROPS, max_leaves: int = 8) -> st.SearchStrategy:
    """Syntactically co-safe formulas: literals under & | X[!] F U M (satisfied => stays satisfied)."""
    literals = st.tuples(st.sampled_from(props), st.booleans()).map(
        lambda t: spot.formula.ap(t[0]) if t[1] else spot.formula.Not(spot.formula.ap(t[0]))
    )

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            st.tuples(st.sampled_from(("X[!]", "F")), children).map(lambda t: _automata_unop(*t)),
            st.tuples(st.sampled_from(("&", "|", "U", "M")), children, children).map(
                lambda t: _automata_binop(*t)
            ),
        )

    return st.recursive(literals, extend, max_leaves=max_leaves)


def automata_letters(props: tuple[str, ...] = AUTOMATA_PROPS) -> st.SearchStrategy:
    """A letter: any subset of ``props`` (empty letters and several true propositions included)."""
    return st.frozensets(st.sampled_from(props))


def automata_traces(
    props: tuple[str, ...] = AUTOMATA_PROPS, min_size: int = 1, max_size: int = 7
) -> st.SearchStrategy:
    """A finite trace (list of letters); non-empty by default."""
    return st.lists(automata_letters(props), min_size=min_size, max_size=max_size)


def automata_trace_batches(
    count: int, props: tuple[str, ...] = AUTOMATA_PROPS, min_size: int = 1, max_size: int = 7
) -> st.SearchStrategy:
    """Exactly ``count`` traces (see ``automata_traces``), to check against one formula."""
    return st.lists(automata_traces(props, min_size, max_size), min_size=count, max_size=count)


def _automata_with_props(f: spot.formula, p: str) -> spot.formula:
    """``f`` if it has a proposition, else ``f xor p`` (which depends on ``p`` at position 0)."""
    if spot.atomic_prop_collect(f):
        return f
    return spot.formula.binop(spot.op_Xor, f, spot.formula.ap(p))


def automata_formulas_with_props(props: tuple[str, ...] = AUTOMATA_PROPS, max_leaves: int = 8) -> st.SearchStrategy:
    """Like ``automata_formulas``, but every formula has at least one proposition (by ``.map``)."""
    return st.tuples(automata_formulas(props, max_leaves), st.sampled_from(props)).map(
        lambda t: _automata_with_props(*t)
    )


def _automata_rewrite(f: spot.formula, choice: int) -> spot.formula:
    """A language-preserving rewrite of ``f`` over the same propositions (``f`` has >= 1)."""
    p = spot.formula.ap(sorted(q.ap_name() for q in spot.atomic_prop_collect(f))[-1])
    return [
        spot.formula.And([f, spot.formula.Or([p, spot.formula.Not(p)])]),
        spot.formula.Or([f, spot.formula.And([f, p])]),
        spot.formula.Or([f, spot.formula.And([p, spot.formula.Not(p)])]),
    ][choice]


def automata_equivalent_pairs(props: tuple[str, ...] = AUTOMATA_PROPS, max_leaves: int = 10) -> st.SearchStrategy:
    """``(f, g)``: ``g`` is one of three language-preserving rewrites of ``f`` (same propositions)."""
    return st.tuples(automata_formulas_with_props(props, max_leaves), st.integers(0, 2)).map(
        lambda t: (t[0], _automata_rewrite(*t))
    )


def automata_renamings(props: tuple[str, ...] = AUTOMATA_PROPS) -> st.SearchStrategy:
    """An injective renaming of ``props`` into catalogue-like names (order not preserved)."""
    names = ("fridge", "stove", "kitchen_cabinet", "a", "b", "c", "sofa", "p1", "zz")
    return st.permutations(names).map(lambda perm: dict(zip(props, perm[: len(props)])))


# ---- homegrid: maps and catalogues ----------------------------------------------------

HOMEGRID_LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def _homegrid_reachable(walls: list[list[bool]], start: tuple[int, int]) -> set[tuple[int, int]]:
    """Cells reachable from ``start`` by 4-neighbour moves (an independent flood fill)."""
    height, width = len(walls), len(walls[0])
    seen, todo = {start}, [start]
    while todo:
        x, y = todo.pop()
        for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
            if 0 <= nx < width and 0 <= ny < height and not walls[ny][nx] and (nx, ny) not in seen:
                seen.add((nx, ny))
                todo.append((nx, ny))
    return seen


@st.composite
def homegrid_maps(draw, max_width: int = 12, max_height: int = 9, max_objects: int = 8):
    """A valid (map text, objects TOML, expected facts) triple, with >= 1 object.

    Walls are random; the start cell is floor; objects sit on distinct floor cells
    reachable from the start; some other floor cells become doors; with a zone grid
    or without. ``expected`` holds ``width``, ``height``, ``start`` (x, y), ``walls``
    (list of rows of bools), ``objects`` (name -> (letter, zone, (x, y))).
    """
    width = draw(st.integers(2, max_width))
    height = draw(st.integers(1, max_height))
    walls = [[draw(st.booleans()) for _ in range(width)] for _ in range(height)]
    start = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    walls[start[1]][start[0]] = False
    # one floor neighbour, so that at least one object fits
    walls[start[1]][start[0] + 1 if start[0] + 1 < width else start[0] - 1] = False
    reach = sorted(_homegrid_reachable(walls, start) - {start}, key=lambda c: (c[1], c[0]))
    n = draw(st.integers(1, min(max_objects, len(reach))))
    cells = draw(st.permutations(reach))[:n]
    letters = draw(st.permutations(HOMEGRID_LETTERS))[:n]
    zone_names = ("kitchen", "bathroom", "garage")
    zone_chars = ("k", "b", "g")
    use_zone_grid = draw(st.booleans())
    objects = {}
    for i, (cell, letter) in enumerate(zip(cells, letters)):
        objects[f"obj_{i}"] = (letter, zone_names[draw(st.integers(0, 2))], cell)
    rows = [["#" if walls[y][x] else "." for x in range(width)] for y in range(height)]
    for name, (letter, _, (x, y)) in objects.items():
        rows[y][x] = letter
    rows[start[1]][start[0]] = "@"
    taken = {c for _, _, c in objects.values()} | {start}
    for y in range(height):
        for x in range(width):
            if rows[y][x] == "." and (x, y) not in taken and draw(st.integers(0, 9)) == 9:
                rows[y][x] = "+"
    text = "\n".join("".join(r) for r in rows) + "\n"
    if use_zone_grid:
        zrows = [["#" if walls[y][x] else "." for x in range(width)] for y in range(height)]
        for y in range(height):
            for x in range(width):
                if not walls[y][x] and rows[y][x] not in "+@":
                    zrows[y][x] = draw(st.sampled_from(zone_chars + (".",)))
        for name, (letter, zone, (x, y)) in objects.items():
            zrows[y][x] = zone_chars[zone_names.index(zone)]
        text += "\n" + "\n".join("".join(r) for r in zrows) + "\n"
    toml = ""
    if use_zone_grid:
        toml += "[zones]\n" + "".join(f'{c} = "{z}"\n' for c, z in zip(zone_chars, zone_names)) + "\n"
    for name, (letter, zone, _) in objects.items():
        toml += (f'[[object]]\nname = "{name}"\nletter = "{letter}"\nzone = "{zone}"\n'
                 f'description = "The {name} of the {zone}."\n\n')
    expected = {"width": width, "height": height, "start": start, "walls": walls, "objects": objects}
    return text, toml, expected


def homegrid_walks(max_steps: int = 300) -> st.SearchStrategy:
    """A ``(seed, n)`` pair: a reset seed that also seeds ``n`` random actions (1 <= n <= max_steps)."""
    return st.tuples(st.integers(0, 2**32 - 1), st.integers(1, max_steps))


# ---- ltlaux: catalogues, tasks and learner configurations -----------------------------

# -- generation (gen_*): small catalogues and formulas over their object names --

GEN_ZONE_WORDS = {
    "kitchen": "kitchen cooking food stove",
    "bathroom": "bathroom washing water towel",
    "bedroom": "bedroom sleeping bed night",
}


class GenObject:
    """A catalogue object for the generation tests: ``name``, ``zone``, ``description``."""

    __slots__ = ("name", "zone", "description")

    def __init__(self, name: str, zone: str, description: str) -> None:
        self.name, self.zone, self.description = name, zone, description

    def __repr__(self) -> str:
        return f"GenObject({self.name!r}, {self.zone!r})"


@st.composite
def gen_catalogues(draw, min_objects: int = 4, max_objects: int = 9, max_zones: int = 3):
    """A list of ``GenObject`` in 1..3 zones whose descriptions share their zone's words."""
    n = draw(st.integers(min_objects, max_objects))
    zones = list(GEN_ZONE_WORDS)[: draw(st.integers(1, max_zones))]
    out = []
    for i in range(n):
        zone = zones[i % len(zones)] if i < len(zones) else draw(st.sampled_from(zones))
        extra = draw(st.sampled_from(["red", "small", "old", "round", "tall", "metal"]))
        out.append(GenObject(f"obj_{i}", zone, f"the {extra} object {i} of the {GEN_ZONE_WORDS[zone]}"))
    return out


_GEN_UNARY = ("!", "F", "G", "X")
_GEN_BINARY = ("&", "|", "U", "R", "->")


def gen_formulas(names, max_leaves: int = 5):
    """Formula texts built as ASTs (``st.recursive``) over the given proposition names."""
    leaves = st.sampled_from(list(names))

    def extend(children):
        unary = st.tuples(st.sampled_from(_GEN_UNARY), children).map(lambda t: f"{t[0]}({t[1]})")
        binary = st.tuples(st.sampled_from(_GEN_BINARY), children, children).map(
            lambda t: f"({t[1]}) {t[0]} ({t[2]})"
        )
        return unary | binary

    fallback = f"F({list(names)[0]})"
    return st.recursive(leaves, extend, max_leaves=max_leaves).map(lambda text: _gen_with_props(text, fallback))


def _gen_with_props(text: str, fallback: str) -> str:
    """``text``, unless Spot simplifies it to a constant (e.g. ``a -> a``): then ``fallback``."""
    import spot

    return text if spot.atomic_prop_collect(spot.formula(text)) else fallback


@st.composite
def gen_catalogue_and_formula(draw, max_props: int = 3, max_leaves: int = 5):
    """``(catalogue, formula text)``: a formula over at most ``max_props`` of the catalogue's objects."""
    cat = draw(gen_catalogues())
    k = draw(st.integers(1, min(max_props, len(cat))))
    names = [o.name for o in draw(st.permutations(cat))[:k]]
    return cat, draw(gen_formulas(names, max_leaves=max_leaves))


def gen_seeds(max_seed: int = 5):
    """A seed in ``0..max_seed`` (for k-means, tie-breaking and the baselines)."""
    return st.integers(0, max_seed)


def gen_texts(max_texts: int = 8, max_size: int = 30):
    """A non-empty list of arbitrary texts (any unicode, empty texts included) to encode."""
    return st.lists(st.text(max_size=max_size), min_size=1, max_size=max_texts)


def gen_label_pairs(max_label: int = 3, max_size: int = 30):
    """Two labellings of the same 2..30 items, as ``(labels_a, labels_b)``."""
    pairs = st.lists(st.tuples(st.integers(0, max_label), st.integers(0, max_label)), min_size=2, max_size=max_size)
    return pairs.map(lambda ps: ([p[0] for p in ps], [p[1] for p in ps]))


@st.composite
def gen_catalogue_formula_and_mapping(draw, max_props: int = 3):
    """``(catalogue, formula text, mapping)``: every proposition mapped to any catalogue object
    (not necessarily injective)."""
    import spot

    cat, text = draw(gen_catalogue_and_formula(max_props=max_props))
    names = [o.name for o in cat]
    props = sorted(p.ap_name() for p in spot.atomic_prop_collect(spot.formula(text)))
    return cat, text, {p: draw(st.sampled_from(names)) for p in props}


@st.composite
def gen_catalogue_formula_and_pools(draw, max_props: int = 3, max_pool: int = 4):
    """``(catalogue, formula text, pools)``: for every proposition (sorted) a list of 1..4
    distinct candidate objects of the catalogue."""
    import spot

    cat, text = draw(gen_catalogue_and_formula(max_props=max_props))
    names = [o.name for o in cat]
    props = sorted(p.ap_name() for p in spot.atomic_prop_collect(spot.formula(text)))
    pool = st.lists(st.sampled_from(names), min_size=1, max_size=max_pool, unique=True)
    return cat, text, [draw(pool) for _ in props]


def gen_generation_requests(max_seed: int = 3):
    """``(catalogue, formula text, seed, include_own)`` for ``generate_auxiliary_tasks``."""
    return st.tuples(gen_catalogue_and_formula(), gen_seeds(max_seed), st.booleans()).map(
        lambda t: (t[0][0], t[0][1], t[1], t[2])
    )


def gen_sequence_requests(max_length: int = 4, max_n: int = 5, max_seed: int = 100):
    """``(length, n, seed)`` for ``random_sequential_tasks`` over five objects."""
    return st.tuples(st.integers(1, max_length), st.integers(0, max_n), gen_seeds(max_seed))


# -- learning (learn_*): sequential task ASTs, small open maps, learner configurations --

LEARN_LETTERS = "ABCDEFGHJKLMNOPQRSTUVWXYZ"


def learn_task_asts(names, max_leaves: int = 4):
    """Sequential-task ASTs (``st.recursive``): ``("F", p)``, ``("then", p, rest)`` for
    ``F(p & rest)`` and ``("avoid", q, p, rest)`` for ``!q U (p & rest)``."""
    props = st.sampled_from(list(names))
    leaves = props.map(lambda p: ("F", p))

    def extend(children):
        then = st.tuples(props, children).map(lambda t: ("then", t[0], t[1]))
        avoid = st.tuples(props, props, children).map(lambda t: ("avoid", t[0], t[1], t[2]))
        return then | avoid

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def learn_render(ast) -> str:
    """The formula text of a ``learn_task_asts`` tree."""
    if ast[0] == "F":
        return f"F {ast[1]}"
    if ast[0] == "then":
        return f"F({ast[1]} & {learn_render(ast[2])})"
    return f"(!{ast[1]} U ({ast[2]} & {learn_render(ast[3])}))"


def learn_tasks(names, max_leaves: int = 4):
    """Task formula texts over ``names`` (sequences with optional avoidance)."""
    return learn_task_asts(names, max_leaves).map(learn_render)


@st.composite
def learn_small_maps(draw, min_objects: int = 2, max_objects: int = 4):
    """``(map_text, objects_toml, names)``: an open room of 3..6 x 2..4 floor cells with
    the start ``@`` and 2..4 objects on distinct cells (every cell reachable)."""
    w = draw(st.integers(3, 6))
    h = draw(st.integers(2, 4))
    k = draw(st.integers(min_objects, max_objects))
    cells = draw(st.permutations(range(w * h)))[: k + 1]
    rows = [["."] * w for _ in range(h)]
    start, objects = cells[0], cells[1:]
    rows[start // w][start % w] = "@"
    names = [f"obj_{LEARN_LETTERS[i].lower()}" for i in range(k)]
    for i, c in enumerate(objects):
        rows[c // w][c % w] = LEARN_LETTERS[i]
    text = "\n".join(["#" * (w + 2)] + ["#" + "".join(r) + "#" for r in rows] + ["#" * (w + 2)]) + "\n"
    toml = "".join(
        f'[[object]]\nname = "{n}"\nletter = "{LEARN_LETTERS[i]}"\nzone = "room"\ndescription = "Object {i}."\n\n'
        for i, n in enumerate(names)
    )
    return text, toml, names


def learn_configs(max_steps: int = 3_000):
    """Valid ``TrainConfig`` keyword dictionaries with small step counts."""
    return st.fixed_dictionaries({
        "alpha": st.floats(0.05, 1.0),
        "gamma": st.floats(0.5, 1.0),
        "epsilon": st.floats(0.0, 1.0),
        "q_init": st.sampled_from([0.0, 0.5, 1.0]),
        "horizon": st.integers(1, 60),
        "steps": st.integers(0, max_steps),
        "eval_interval": st.integers(1, 1_000),
        "seed": st.integers(0, 2**32 - 1),
        "chunk_steps": st.integers(1, 700),
    })


def learn_behaviours():
    """The behaviour names of ``ltlaux.learning.BEHAVIOURS``."""
    return st.sampled_from(["epsilon-greedy", "random", "round-robin"])


def learn_seeds(max_seed: int = 99):
    """Run seeds ``0..max_seed``."""
    return st.integers(0, max_seed)


def learn_steps(low: int, high: int):
    """A step count (a chunk size, a split point) in ``[low, high]``."""
    return st.integers(low, high)


def learn_kernel_configs():
    """``TrainConfig`` keywords for kernel-vs-reference runs on small maps: exact and
    partial steps, zero and optimistic initial values, a short horizon (many resets)."""
    return st.fixed_dictionaries({
        "alpha": st.sampled_from([0.3, 1.0]),
        "gamma": st.just(0.9),
        "epsilon": st.just(0.25),
        "q_init": st.sampled_from([0.0, 1.0]),
        "horizon": st.just(15),
        "seed": learn_seeds(),
    })


@st.composite
def learn_maps_and_tasks(draw, num_tasks: int = 3, first: str | None = None):
    """``(map_text, objects_toml, names, tasks)``: a ``learn_small_maps`` room and
    ``num_tasks`` ``learn_tasks`` over its objects; ``first="F"`` makes the first task
    ``F o1``, ``first="then"`` makes it ``F(o1 & F o2)`` (a target that is never decided
    by the start cell)."""
    text, toml, names = draw(learn_small_maps())
    tasks = [draw(learn_tasks(names)) for _ in range(num_tasks)]
    if first == "F":
        tasks = ["F " + names[0]] + tasks
    elif first == "then":
        tasks = ["F(" + names[0] + " & F " + names[1] + ")"] + tasks
    return text, toml, names, tasks


def learn_cut_points():
    """Where in a file to cut or flip, as a fraction in ``[0, 1)``."""
    return st.floats(0.0, 1.0, exclude_max=True)


def learn_bits():
    """A bit position in a byte."""
    return st.integers(0, 7)


# ---- automata: names the identifier rule rejects ------------------------------------------

import re as _re  # noqa: E402

_AUTOMATA_IDENT = _re.compile(r"[a-z][a-z0-9_]*")


def automata_non_identifiers() -> st.SearchStrategy:
    """Strings that are *not* lowercase identifiers ``[a-z][a-z0-9_]*`` (the rule of automata.syntax).

    Half of them start with a valid identifier and go on with a bad character (``a-b``,
    ``aB``, ``a b``, ``a\\n``): exactly the names that a prefix match (``re.match``)
    instead of a full match would let through.
    """
    ident = st.from_regex(_AUTOMATA_IDENT, fullmatch=True).filter(lambda s: len(s) <= 8)
    bad_char = st.characters(blacklist_characters="abcdefghijklmnopqrstuvwxyz0123456789_")
    with_bad_tail = st.tuples(ident, bad_char, st.text(max_size=3)).map(lambda t: t[0] + t[1] + t[2])
    anything = st.text(max_size=8).filter(lambda s: not _AUTOMATA_IDENT.fullmatch(s))
    return st.one_of(with_bad_tail, anything)


# ---- cli: fuzzed command lines ------------------------------------------------------------

#: Formulas a user might type: valid over the house, abstract, capitalised, broken, non-ASCII.
CLI_FORMULAS = (
    "F fridge", "F(fridge & F stove)", "F(kitchen_cabinet & F(cooking_pot & F stove))", "F fridge & G !stove",
    "F(fridge & stove)", "F(a & F b)", "a U b", "X[!] a", "G a", "F Fridge", "F Stove", "F(frige & F stove)",
    "F (", "", " ", "F ü", "F(a &", "{a;b}", "1", "0", "F fridge | F sofa", "!fridge U stove", "GFa",
    "F(fridge & X stove)", "F(fridge & X[!] stove)", "F sofa & F bed", "--", "-x",
)
#: Traces: valid, typo'd, empty, non-ASCII, odd separators.
CLI_TRACES = ("fridge", "fridge;stove", "fridge;stov", "a;;b", "{}", ";", "", " ", "ä", "a,b;c", "A", "a;B",
              "fridge,,stove", "{};{}", "sofa;fridge;stove", "a b", "1", "fridge;" * 5)


def cli_numbers(kind: type) -> st.SearchStrategy:
    """Numbers for an option of type ``kind``: small, zero, negative, large, and non-finite for floats."""
    ints = st.one_of(st.integers(-3, 5), st.sampled_from([0, 1, 7, 100, 10**6, -(10**9), 2**63]))
    if kind is int:
        return ints.map(str) | st.sampled_from(["x", "1.5", "", "1e3"])
    floats = st.one_of(st.floats(-2, 2, allow_nan=False), st.sampled_from([0.0, 1.0, 0.5, 1e9]))
    return st.one_of(ints.map(str), floats.map(repr), st.sampled_from(["nan", "inf", "-inf", "x", ""]))


def cli_paths(root: str, suffixes: tuple[str, ...] = (".png", ".ckpt", ".json", ".toml", ".txt", "")) -> st.SearchStrategy:
    """Paths under ``root`` (existing file, existing directory, missing parent, odd names) and a few absolute ones."""
    names = st.sampled_from(["x", "out", "a b", "dir", "file", "ü"])
    kinds = st.sampled_from(["plain", "file", "dir", "nodir", "under_file"])
    suffix = st.sampled_from(suffixes)

    def build(t: tuple[str, str, str]) -> str:
        kind, name, ext = t
        if kind == "file":
            return f"{root}/file"           # the fixture creates it
        if kind == "dir":
            return f"{root}/dir"            # and this directory
        if kind == "nodir":
            return f"{root}/nodir/{name}{ext}"
        if kind == "under_file":
            return f"{root}/file/{name}{ext}"
        return f"{root}/{name}{ext}"

    fixed = st.sampled_from(["/proc/nope", "/proc/nope/x.png", "", "/nonexistent/x.ckpt"])
    return st.one_of(st.tuples(kinds, names, suffix).map(build), fixed)
# ---- automata: reward machines in reward_machines' text format ---------------------------

RM_PROPS = ("a", "b", "c")


@st.composite
def rm_structures(draw, props: tuple[str, ...] = RM_PROPS, max_states: int = 5):
    """``(initial, terminal, transitions)`` of a random reward machine in reward_machines'
    terms: states are integers, ``transitions`` a list of ``(u1, u2, clauses, reward)`` with
    ``clauses`` a DNF as a list of conjunctions of ``(prop, negated)`` literals (a literal's
    prop may be ``"True"``/``"False"``). Repeated ``(u1, u2)`` pairs and transitions out of
    terminal states occur, as the format allows them."""
    n = draw(st.integers(1, max_states))
    states = st.integers(0, n - 1)
    initial = draw(states)
    terminal = sorted(draw(st.sets(states, max_size=2)))
    literal = st.tuples(st.sampled_from([*props, *props, "True", "False"]), st.booleans())
    clauses = st.lists(st.lists(literal, min_size=1, max_size=3), min_size=1, max_size=3)
    reward = st.one_of(st.integers(-2, 3), st.sampled_from([0.5, -0.25, 1e-3]))
    transitions = draw(st.lists(st.tuples(states, states, clauses, reward), max_size=10))
    return initial, terminal, transitions


def rm_structure_text(structure, *, spaced: bool = False) -> str:
    """The text of an ``rm_structures`` machine (constant rewards, every other one as a bare number)."""
    initial, terminal, transitions = structure
    sep = ", " if spaced else ","
    lines = [f"{initial}  # initial state", "[" + sep.join(map(str, terminal)) + "] # terminal states"]
    for i, (u1, u2, clauses, reward) in enumerate(transitions):
        dnf = "|".join("&".join(("!" if neg else "") + p for p, neg in clause) for clause in clauses)
        r = f"ConstantRewardFunction({reward})" if i % 2 == 0 else f"{reward}"
        lines.append(f"({u1}{sep}{u2}{sep}'{dnf}'{sep}{r})")
    return "\n".join(lines) + "\n"


# ---- homegrid: maps with walls between cells and objects without letters ------------------

_HOMEGRID_MOVES = ((0, -1), (1, 0), (0, 1), (-1, 0))


def _homegrid_reachable_between(width: int, height: int, blocked: set, start: tuple[int, int]) -> set:
    """Cells reachable from ``start`` on an all-floor grid with walls between cells (``blocked``
    holds frozensets of two cells)."""
    seen, todo = {start}, [start]
    while todo:
        x, y = todo.pop()
        for dx, dy in _HOMEGRID_MOVES:
            n = (x + dx, y + dy)
            if 0 <= n[0] < width and 0 <= n[1] < height and n not in seen and frozenset(((x, y), n)) not in blocked:
                seen.add(n)
                todo.append(n)
    return seen


@st.composite
def homegrid_wall_maps(draw, max_width: int = 8, max_height: int = 6, max_objects: int = 6):
    """``(map text, objects TOML, expected)``: an all-floor room with random walls between
    cells and objects without a letter on random reachable cells (several may share one),
    plus at most one lettered object. ``expected``: ``width``, ``height``, ``start``,
    ``blocked`` (frozensets of two cells), ``labels`` ((x, y) -> set of names)."""
    width = draw(st.integers(2, max_width))
    height = draw(st.integers(1, max_height))
    start = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    pairs = [((x, y), (x + 1, y)) for y in range(height) for x in range(width - 1)] + \
            [((x, y), (x, y + 1)) for y in range(height - 1) for x in range(width)]
    walls = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
    blocked = {frozenset(p) for p in walls}
    reach = sorted(_homegrid_reachable_between(width, height, blocked, start) - {start}, key=lambda c: (c[1], c[0]))
    assume(reach)
    labels: dict = {}
    parts = []
    if walls:
        flip = draw(st.booleans())  # either order of the two cells
        parts.append("walls = [" + ", ".join(
            f"[{b[0]}, {b[1]}, {a[0]}, {a[1]}]" if flip else f"[{a[0]}, {a[1]}, {b[0]}, {b[1]}]" for a, b in walls) + "]\n")
    rows = [["." for _ in range(width)] for _ in range(height)]
    rows[start[1]][start[0]] = "@"
    n = draw(st.integers(1, max_objects))
    for i in range(n):
        cells = draw(st.lists(st.sampled_from(reach), min_size=1, max_size=3, unique=True))
        name = f"thing_{i}"
        parts.append(f'[[object]]\nname = "{name}"\nzone = "room"\ndescription = "Thing {i}."\n'
                     "cells = [" + ", ".join(f"[{x}, {y}]" for x, y in cells) + "]\n")
        for c in cells:
            labels.setdefault(c, set()).add(name)
    if draw(st.booleans()):
        x, y = draw(st.sampled_from(reach))
        rows[y][x] = "Q"
        parts.append('[[object]]\nname = "queen"\nletter = "Q"\nzone = "room"\ndescription = "A queen."\n')
        labels.setdefault((x, y), set()).add("queen")
    text = "\n".join("".join(r) for r in rows) + "\n"
    expected = {"width": width, "height": height, "start": start, "blocked": blocked, "labels": labels}
    return text, "\n".join(parts), expected


# --- transition graphs (ltlaux.envs.graphs, ltlaux.generation.feasibility) ---------------


@st.composite
def feasibility_graphs(draw, props: tuple[str, ...] = AUTOMATA_PROPS, max_states: int = 6):
    """A small transition graph: letters over ``props``, edges some of which end the
    episode, one or more starts; returned as ``(letters, edges, starts)``."""
    n = draw(st.integers(1, max_states))
    letters = [draw(automata_letters(props)) for _ in range(n)]
    pairs = st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), st.booleans())
    edges = draw(st.lists(pairs, max_size=3 * n))
    starts = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=2))
    return letters, edges, starts
