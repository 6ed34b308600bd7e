"""The public API is documented by example and typed.

Public = every function and class named in a module's ``__all__`` and defined in that
module, over every module of ``automata``, ``homegrid`` and ``ltlaux``. Each must have a
docstring with a runnable ``>>>`` example (the doctests run with ``--doctest-modules``),
and each public function, method and property must annotate its parameters and return.
A module with public top-level functions or classes must declare ``__all__``, so that
leaving it out does not hide them from these checks.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from collections.abc import Callable, Iterator
from types import ModuleType
from typing import Any

PACKAGES = ("automata", "homegrid", "ltlaux")

#: Modules (or packages) whose examples the lead is still writing: excluded from the
#: example check and from the ``__all__`` check until then (``ltlaux.commands.demo``,
#: ``house``, ``experiment`` and ``ltlaux.experiments.paper`` have public functions but
#: no ``__all__`` yet). Empty this set when they are done; an entry whose public
#: names all have an example fails ``test_lead_pending_is_still_needed``.
LEAD_PENDING: frozenset[str] = frozenset()

#: Modules with public top-level functions or classes but no ``__all__`` (which would
#: hide them from every check here), with the reason. Keep it small.
NO_ALL_OK: dict[str, str] = {
    "ltlaux.cli": "the entry point: cli.py is a shared file outside this check's owners; "
                  "build_parser has an example, main is exercised by every command's example",
}

#: Public callables allowed to miss an annotation, with the reason. Keep it small.
UNANNOTATED_OK: dict[str, str] = {}


def _pending(module: str, pending: frozenset[str] = LEAD_PENDING) -> bool:
    """Whether ``module`` is, or is inside, an entry of ``pending`` (:data:`LEAD_PENDING`).

    >>> p = frozenset({"ltlaux.experiments"})
    >>> _pending("ltlaux.experiments.report", p), _pending("ltlaux.experimental", p)
    (True, False)
    """
    return any(module == p or module.startswith(p + ".") for p in pending)


def modules() -> list[ModuleType]:
    out = []
    for name in PACKAGES:
        pkg = importlib.import_module(name)
        out.append(pkg)
        out += [importlib.import_module(i.name) for i in pkgutil.walk_packages(pkg.__path__, name + ".")]
    return out


def public_objects() -> Iterator[tuple[str, Any]]:
    """``(qualified name, object)`` of every public function and class."""
    for m in modules():
        for n in getattr(m, "__all__", []):
            o = getattr(m, n, None)
            if (inspect.isfunction(o) or inspect.isclass(o)) and o.__module__ == m.__name__:
                yield f"{m.__name__}.{n}", o


def public_callables() -> Iterator[tuple[str, Callable[..., Any]]]:
    """Public functions, and the public methods, class/static methods and properties of public classes."""
    for name, o in public_objects():
        if inspect.isfunction(o):
            yield name, o
            continue
        for attr, v in vars(o).items():
            if attr.startswith("_"):
                continue
            if inspect.isfunction(v):
                yield f"{name}.{attr}", v
            elif isinstance(v, (classmethod, staticmethod)):
                yield f"{name}.{attr}", v.__func__
            elif isinstance(v, property) and v.fget is not None:
                yield f"{name}.{attr}", v.fget


def missing_annotations(fn: Callable[..., Any]) -> list[str]:
    """Parameters (and ``return``) of ``fn`` without an annotation; ``self``/``cls`` are exempt.

    >>> def f(a: int, b, *args, **kw) -> None: ...
    >>> missing_annotations(f)
    ['b', '*args', '**kw']
    >>> missing_annotations(lambda: 0)
    ['return']
    """
    sig = inspect.signature(fn)
    bad = []
    for i, (p, v) in enumerate(sig.parameters.items()):
        if i == 0 and p in ("self", "cls"):
            continue
        if v.annotation is inspect.Parameter.empty:
            prefix = {v.VAR_POSITIONAL: "*", v.VAR_KEYWORD: "**"}.get(v.kind, "")
            bad.append(prefix + p)
    if sig.return_annotation is inspect.Signature.empty:
        bad.append("return")
    return bad


def test_the_walk_finds_the_public_api() -> None:
    names = dict(public_objects())
    for expected in ("automata.compiler.compile_dfa", "homegrid.env.HomeGridEnv", "ltlaux.generation.generate.generate_auxiliary_tasks",
                     "ltlaux.learning.train.train"):
        assert expected in names
    assert len(names) > 100


def undeclared_public_names(m: ModuleType) -> list[str]:
    """Public top-level functions/classes of a module that has no ``__all__``."""
    if hasattr(m, "__all__"):
        return []
    return [n for n, o in vars(m).items() if not n.startswith("_")
            and (inspect.isfunction(o) or inspect.isclass(o)) and o.__module__ == m.__name__]


def test_every_module_with_public_names_declares_all() -> None:
    bad = {m.__name__: names for m in modules()
           if not _pending(m.__name__) and m.__name__ not in NO_ALL_OK and (names := undeclared_public_names(m))}
    assert bad == {}, "declare __all__ in:\n" + "\n".join(f"{k}: {v}" for k, v in bad.items())
    stale = sorted(n for n in NO_ALL_OK if not undeclared_public_names(importlib.import_module(n)))
    assert stale == [], f"remove {stale} from NO_ALL_OK"


def test_every_public_function_and_class_has_an_example() -> None:
    missing = sorted(name for name, o in public_objects()
                     if not _pending(o.__module__) and ">>>" not in (inspect.getdoc(o) or ""))
    assert missing == [], "no >>> example:\n" + "\n".join(missing)


def test_lead_pending_is_still_needed() -> None:
    # A pending module (or package) that has public names, all with an example, is done:
    # drop it from LEAD_PENDING. (One without public names yet has nothing to decide.)
    objs = [o for _, o in public_objects() if _pending(o.__module__)]
    def under(p: str, m: str) -> bool:
        return m == p or m.startswith(p + ".")
    done = sorted(p for p in LEAD_PENDING
                  if any(under(p, o.__module__) for o in objs)
                  and all(">>>" in (inspect.getdoc(o) or "") for o in objs if under(p, o.__module__)))
    assert done == [], f"remove {done} from LEAD_PENDING"


def test_every_public_callable_is_annotated() -> None:
    bad = {name: missing for name, fn in public_callables()
           if name not in UNANNOTATED_OK and (missing := missing_annotations(fn))}
    assert bad == {}, "\n".join(f"{k}: {v}" for k, v in bad.items())


def test_annotation_allowlist_is_still_needed() -> None:
    fns = dict(public_callables())
    stale = sorted(n for n in UNANNOTATED_OK if n not in fns or not missing_annotations(fns[n]))
    assert stale == [], f"remove {stale} from UNANNOTATED_OK"
