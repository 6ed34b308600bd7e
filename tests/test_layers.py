"""Project-wide structure checks, read from the source with :mod:`ast` (no imports needed).

- Layers: ``automata`` (formal methods) imports neither ``homegrid`` nor ``ltlaux`` nor
  any learning / environment library; ``homegrid`` (the environment) imports neither
  ``automata`` nor ``ltlaux`` nor Spot. Imports only point ``ltlaux -> automata, homegrid``.
- One randomness path: no file of the packages or of ``benchmarks/`` touches global random
  state (the stdlib :mod:`random`, or NumPy's legacy ``np.random.*`` functions); the only
  NumPy forms allowed are ``np.random.default_rng`` and ``np.random.Generator`` (plus the
  ``PCG64`` bit generator, to restore a saved generator state).
- Each package ships ``py.typed``.
- No import cycle anywhere in the three packages, function-level imports included, and
  inside ``ltlaux`` no arrow from a lower layer to a higher one (:data:`LTLAUX_LAYERS`):
  the foundations, then ``envs``, then ``generation`` and ``learning`` side by side
  (neither imports the other), then ``experiments``, ``commands``, and the package's
  front (``cli``, ``__init__``). Inside ``learning`` the two learners (``tabular``,
  ``deep``) stand on the pipeline's base modules and import neither each other nor the
  pipeline's loop (:data:`LEARNING_BASE`).

The checkers are themselves tested on small snippets below, so a check that cannot fail
would show up as a failing self-test.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("automata", "homegrid", "ltlaux")

FORBIDDEN_IMPORTS: dict[str, frozenset[str]] = {
    "automata": frozenset({"homegrid", "ltlaux", "gymnasium", "gym", "sklearn", "torch", "numba",
                           "sentence_transformers"}),
    "homegrid": frozenset({"automata", "ltlaux", "spot"}),
}
RANDOMNESS_DIRS = ("automata", "homegrid", "ltlaux", "benchmarks")
#: The only attributes of ``numpy.random`` a file may use: none of them touches global state.
ALLOWED_NUMPY_RANDOM = frozenset({"default_rng", "Generator", "PCG64"})
#: Words that must not appear anywhere in a file, not even in a docstring example.
FORBIDDEN_TEXT = ("import random", "np.random.seed", "np.random.rand", "np.random.randint",
                  "np.random.choice", "np.random.shuffle", "np.random.normal", "np.random.uniform",
                  "np.random.random", "np.random.permutation")


def python_files(*dirs: str) -> list[Path]:
    files = [p for d in dirs for p in sorted((ROOT / d).rglob("*.py")) if "__pycache__" not in p.parts]
    assert files, dirs
    return files


def imported_modules(tree: ast.AST) -> list[tuple[str, int]]:
    """Absolute module names a module imports (statements, ``importlib.import_module``, ``__import__``)."""
    out: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.module, node.lineno))
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                and isinstance(node.args[0].value, str):
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else fn.id if isinstance(fn, ast.Name) else ""
            if name in ("import_module", "__import__"):
                out.append((node.args[0].value, node.lineno))
    return out


def forbidden_words(text: str) -> list[str]:
    """The :data:`FORBIDDEN_TEXT` words that occur in ``text`` (as whole words)."""
    return [w for w in FORBIDDEN_TEXT if re.search(rf"\b{re.escape(w)}\b", text)]


def _dotted(node: ast.AST) -> str | None:
    parts: list[str] = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return ".".join([node.id, *reversed(parts)])
    return None


def global_random_uses(tree: ast.AST) -> list[tuple[str, int]]:
    """Uses of global random state: ``import random``, legacy ``numpy.random`` functions, ``random.x(...)``."""
    bad: list[tuple[str, int]] = []
    alias: dict[str, str] = {}   # local name -> the module it stands for
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "random" or a.name.startswith("random."):
                    bad.append((f"import {a.name}", node.lineno))
                alias[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "random" or node.module.startswith("random."):
                bad.append((f"from {node.module} import ...", node.lineno))
            for a in node.names:
                full = f"{node.module}.{a.name}"
                alias[a.asname or a.name] = full
                if node.module == "numpy.random" and a.name not in ALLOWED_NUMPY_RANDOM:
                    bad.append((f"from numpy.random import {a.name}", node.lineno))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            dotted = _dotted(node)
            if dotted is None:
                continue
            head, _, rest = dotted.partition(".")
            resolved = alias.get(head, head) + ("." + rest if rest else "")
            if resolved.startswith("numpy.random."):
                name = resolved.split(".")[2]
                if name not in ALLOWED_NUMPY_RANDOM:
                    bad.append((dotted, node.lineno))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "random":
            bad.append((f"random.{node.func.attr}(...)", node.lineno))
    return sorted(set(bad), key=lambda x: x[1])


# ---- the checkers catch what they should -------------------------------------------------------


@pytest.mark.parametrize("source", [
    "import random",
    "from random import choice",
    "import numpy as np\nnp.random.seed(0)",
    "import numpy as np\nx = np.random.rand(3)",
    "import numpy as xp\nxp.random.permutation(3)",
    "import numpy\nnumpy.random.shuffle(a)",
    "from numpy import random as npr\nnpr.normal()",
    "from numpy.random import randint",
    "import numpy.random as nr\nnr.uniform()",
    "random.choice([1, 2])",
    "import numpy as np\nstate = np.random.get_state()",
])
def test_random_checker_flags_global_state(source: str) -> None:
    assert global_random_uses(ast.parse(source))


@pytest.mark.parametrize("source", [
    "import numpy as np\nrng = np.random.default_rng(0)\nrng.random(3); rng.choice(3); rng.permutation(3)",
    "import numpy as np\ndef f(rng: np.random.Generator) -> None: ...",
    "import numpy as np\nrng = np.random.Generator(np.random.PCG64())",
    "from numpy.random import default_rng",
])
def test_random_checker_accepts_generators(source: str) -> None:
    assert global_random_uses(ast.parse(source)) == []


def test_text_checker_matches_whole_words() -> None:
    assert forbidden_words(">>> import random\n>>> np.random.seed(1)") == ["import random", "np.random.seed"]
    assert forbidden_words("from ltlaux.generation.generate import random_swap_tasks; rng.random()") == []


def test_import_checker_sees_every_form() -> None:
    tree = ast.parse("import a.b\nfrom c.d import e\nfrom . import f\nimportlib.import_module('g')\n__import__('h')")
    assert [m for m, _ in imported_modules(tree)] == ["a.b", "c.d", "g", "h"]


# ---- the project -------------------------------------------------------------------------------


@pytest.mark.parametrize("package", sorted(FORBIDDEN_IMPORTS))
def test_layers_import_only_downwards(package: str) -> None:
    forbidden = FORBIDDEN_IMPORTS[package]
    bad = [f"{path.relative_to(ROOT)}:{line}: imports {module}"
           for path in python_files(package)
           for module, line in imported_modules(ast.parse(path.read_text(encoding="utf-8")))
           if module.split(".")[0] in forbidden]
    assert bad == []


@pytest.mark.parametrize(("package", "action"), [
    ("automata", "automata.compile_dfa('F a').accepts([{'a'}])"),
    ("homegrid", "homegrid.make().reset(seed=0)"),
])
def test_importing_a_layer_loads_no_forbidden_module(package: str, action: str) -> None:
    names = sorted(FORBIDDEN_IMPORTS[package])
    code = (f"import sys, {package}; {action}; "
            f"print(sorted(m for m in {names!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_no_global_random_state() -> None:
    bad = [f"{path.relative_to(ROOT)}:{line}: {what}"
           for path in python_files(*RANDOMNESS_DIRS)
           for what, line in global_random_uses(ast.parse(path.read_text(encoding="utf-8")))]
    assert bad == []


def test_no_global_random_state_even_in_text() -> None:
    # Also catches docstring examples and code in strings, which the AST check does not see.
    bad = [f"{path.relative_to(ROOT)}: {word}"
           for path in python_files(*RANDOMNESS_DIRS)
           for word in forbidden_words(path.read_text(encoding="utf-8"))]
    assert bad == []


@pytest.mark.parametrize("package", PACKAGES)
def test_package_ships_py_typed(package: str) -> None:
    assert (ROOT / package / "py.typed").is_file()
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert "py.typed" in data["tool"]["setuptools"]["package-data"][package]


# ---- import cycles and layers inside ltlaux ------------------------------------------------------

#: Layers of ``ltlaux``, lowest first: a module may import its own layer or a lower one.
LTLAUX_LAYERS: tuple[tuple[str, ...], ...] = (
    ("ltlaux.errors", "ltlaux._atomic", "ltlaux.jsonio", "ltlaux._check", "ltlaux.plotting", "ltlaux._moved"),
    ("ltlaux.envs",),
    ("ltlaux.generation", "ltlaux.learning"),
    ("ltlaux.experiments",),
    ("ltlaux.commands",),
    ("ltlaux.cli", "ltlaux"),
)
#: Siblings of one layer that must not import each other.
SIBLINGS = (("ltlaux.generation", "ltlaux.learning"), ("ltlaux.learning.tabular", "ltlaux.learning.deep"))
#: What the two learners may import of the pipeline: its base, not its loop.
LEARNING_BASE = frozenset({"ltlaux.learning.config", "ltlaux.learning.tasks", "ltlaux.learning.states",
                           "ltlaux.learning.counters", "ltlaux.learning.evaluation", "ltlaux.learning.optimum",
                           "ltlaux.learning.learner", "ltlaux.learning.checkpoint", "ltlaux.learning.sources",
                           "ltlaux.learning.behaviour", "ltlaux.learning.transitions", "ltlaux.learning.growth"})


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def import_graph(files: list[Path]) -> dict[str, set[str]]:
    """Module -> the project modules it imports anywhere in its body (function-level too).

    ``from package import name`` points at ``package.name`` when that is a module of the
    tree, else at ``package``; relative imports are resolved against the module."""
    names = {module_name(p) for p in files}
    graph: dict[str, set[str]] = {}
    for path in files:
        me = module_name(path)
        package = me if path.name == "__init__.py" else me.rpartition(".")[0]
        out: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")
                    anchor = anchor[: len(anchor) - (node.level - 1)] if node.level > 1 else anchor
                    base = ".".join(anchor + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in names else base for a in node.names]
            for t in targets:
                while t and t not in names:          # a name inside a module: the module
                    t = t.rpartition(".")[0]
                if t and t != me:
                    out.add(t)
        graph[me] = out
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def layer_of(module: str) -> int:
    best, rank = -1, -1
    for r, prefixes in enumerate(LTLAUX_LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), r
    return rank


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    bad = []
    for a, targets in graph.items():
        if not a.startswith("ltlaux"):
            continue
        for b in targets:
            if not b.startswith("ltlaux") or b == "ltlaux._moved":
                continue
            if layer_of(b) > layer_of(a):
                bad.append(f"{a} -> {b}")
            for x, y in SIBLINGS:
                if (a.startswith(x) and b.startswith(y)) or (a.startswith(y) and b.startswith(x)):
                    bad.append(f"{a} -> {b} (siblings)")
            learner = a.startswith(("ltlaux.learning.tabular", "ltlaux.learning.deep"))
            if learner and b.startswith("ltlaux.learning") and not b.startswith(("ltlaux.learning.tabular",
                                                                                 "ltlaux.learning.deep")):
                if b not in LEARNING_BASE:
                    bad.append(f"{a} -> {b} (a learner imports the pipeline's loop)")
    return sorted(set(bad))


def test_the_cycle_and_layer_checkers_catch_what_they_should(tmp_path) -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
    assert upward_imports({"ltlaux.envs.x": {"ltlaux.learning.y"}}) == ["ltlaux.envs.x -> ltlaux.learning.y"]
    assert upward_imports({"ltlaux.generation.x": {"ltlaux.learning"}}) == \
        ["ltlaux.generation.x -> ltlaux.learning (siblings)"]
    assert upward_imports({"ltlaux.learning.deep.x": {"ltlaux.learning.trainer", "ltlaux.learning.states"}}) == \
        ["ltlaux.learning.deep.x -> ltlaux.learning.trainer (a learner imports the pipeline's loop)"]
    assert upward_imports({"ltlaux.commands.x": {"ltlaux.envs.y"}}) == []
    # a function-level import counts
    pkg = ROOT / "ltlaux"
    graph = import_graph([pkg / "plotting.py"])
    assert graph == {"ltlaux.plotting": set()}


def test_no_import_cycle_in_any_package() -> None:
    graph = import_graph(python_files(*PACKAGES))
    assert cycles(graph) == []


def test_no_arrow_from_a_lower_layer_to_a_higher_one() -> None:
    graph = import_graph(python_files("ltlaux"))
    assert upward_imports(graph) == []


def test_no_file_cites_a_brief_outside_the_repository() -> None:
    # the semantics the code relies on are written in docs/semantics.md and cited from there
    files = [p for d in (*PACKAGES, "tests", "benchmarks", "docs", "notebooks") for p in (ROOT / d).rglob("*")
             if p.suffix in (".py", ".md", ".ipynb") and "__pycache__" not in p.parts and p != Path(__file__)]
    files.append(ROOT / "README.md")
    bad = [str(p.relative_to(ROOT)) for p in files if "DESIGN" + ".md" in p.read_text(encoding="utf-8")]
    assert bad == []
    assert (ROOT / "docs" / "semantics.md").is_file()
