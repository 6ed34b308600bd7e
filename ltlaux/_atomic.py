"""One atomic file writer for everything the library writes whole: checkpoints, cache entries, reports.

:func:`atomic_write` writes to a temporary file ``.<name>.tmp.<random>`` in the target's
folder, flushes and ``fsync``-s it, renames it over the target with ``os.replace`` and
``fsync``-s the folder. A reader therefore sees the old file or the new one, never a
part; a crash may leave the temporary file, which nothing reads. ``durable=False`` skips
the two ``fsync`` calls (for a cache, whose lost entry is only recomputed).

>>> import tempfile, pathlib
>>> with tempfile.TemporaryDirectory() as d:
...     path = pathlib.Path(d) / "out.txt"
...     atomic_write(path, "one"); atomic_write(path, b"two")
...     path.read_text(), sorted(p.name for p in pathlib.Path(d).iterdir())
('two', ['out.txt'])
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write"]


def atomic_write(path: str | os.PathLike[str], data: bytes | str, *, durable: bool = True) -> None:
    """Replace ``path`` by ``data`` (text is written as UTF-8) in one rename; the folder must exist.

    The file gets mode ``0o644``. On any error the temporary file is removed and the
    error propagates; the target is then unchanged.

    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     atomic_write(pathlib.Path(d) / "a.json", '{"x": 1}', durable=False)
    ...     (pathlib.Path(d) / "a.json").read_text()
    '{"x": 1}'
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        raise OSError(f"expected a regular file (or none) to replace at {path}, got "
                                f"{'a directory' if path.is_dir() else 'a FIFO, device or socket'}")
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.tmp.")
    try:
        try:
            os.fchmod(fd, 0o644)
            view = memoryview(payload)
            while view:
                view = view[os.write(fd, view):]
            if durable:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    if durable:
        dir_fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
