"""Names that moved between homegrid's modules: the old ``module.name`` works for one release and warns.

>>> import warnings
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     from homegrid.world import default_map_path
>>> default_map_path.__module__, str(caught[0].message)
('homegrid.house', 'homegrid.world.default_map_path moved to homegrid.house.default_map_path')
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable, Iterable

__all__ = ["moved_to"]


def moved_to(module: str, new: str, names: Iterable[str]) -> Callable[[str], object]:
    """A module-level ``__getattr__`` (PEP 562) for ``module``: ``names`` now live in ``new``.

    ``new`` is imported by ``import homegrid`` before ``module`` can be reached, so it is
    read from ``sys.modules`` (``module`` does not import it).

    >>> getter = moved_to("homegrid.catalogue", "homegrid.objects_file", ["parse_catalogue"])
    >>> getter("nothing")
    Traceback (most recent call last):
    ...
    AttributeError: module 'homegrid.catalogue' has no attribute 'nothing'
    """
    moved = frozenset(names)

    def __getattr__(name: str) -> object:
        if name not in moved:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(f"{module}.{name} moved to {new}.{name}", DeprecationWarning, stacklevel=2)
        return getattr(sys.modules[new], name)

    return __getattr__
