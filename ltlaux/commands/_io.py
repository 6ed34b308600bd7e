"""What every sub-command shares: output checks before work, strict JSON, one progress switch.

- :func:`check_output_file` / :func:`check_output_dir`: an output path (``--checkpoint``,
  ``--png``, ``--plot``, ``--out``, ``--cache-dir``) is checked *before* any work
  starts: the extension, "not a directory" (or "a directory"), the parent exists, and a
  probe file can really be created there (``os.access`` says yes to root even on
  ``/proc``). A bad path is a :class:`~ltlaux.errors.ConfigError` naming the flag, so
  the command line exits 2 with one line, instead of failing after hours of work.
- :func:`print_json`: strict JSON on stdout (:mod:`ltlaux.jsonio`: no ``NaN``/``Infinity``,
  non-finite values become ``null``).
- :func:`progress_enabled`: the single switch for progress on stderr, off with ``--json``
  or ``--no-progress``; :func:`working` shows a status line for long work that has no
  natural count (a Spot translation, loading a large map) once it has run for a second.
- :func:`check_map_objects`: ``--map`` needs its own ``--objects`` (else the map would be
  paired with the built-in house's objects and its letters reported as errors).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ltlaux import jsonio
from ltlaux.errors import ConfigError

__all__ = [
    "check_map_objects", "check_output_dir", "check_output_file", "print_json", "progress_enabled", "special_file_kind",
    "working",
]


def _probe(directory: Path, flag: str, path: object) -> None:
    """Create and delete a file in ``directory``: the only check root cannot pass by permission bits."""
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".ltlaux-probe-")
    except OSError as exc:
        raise ConfigError(f"expected {flag} in a writable directory, got {str(path)!r} "
                          f"(cannot write in {str(directory)!r}: {exc.strerror})") from None
    os.close(fd)
    os.unlink(tmp)


def special_file_kind(path: Path) -> str | None:
    """What ``path`` is when it exists and is not a regular file (nor a directory): a FIFO,
    a device, a socket; writing over it would replace it (or block).

    >>> special_file_kind(Path("/dev/null")), special_file_kind(Path("no/such/file"))
    ('a character device', None)
    """
    import stat

    try:
        mode = path.stat().st_mode
    except OSError:
        return None
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return None


def check_output_file(path: str | os.PathLike[str], flag: str, *, suffixes: tuple[str, ...] = ()) -> Path:
    """Check that ``path`` can be written as a file, before any work; return it as a Path.

    >>> import tempfile, pathlib
    >>> d = tempfile.mkdtemp()
    >>> check_output_file(pathlib.Path(d) / "x.png", "--png", suffixes=(".png",)).name
    'x.png'
    >>> check_output_file("x.txt", "--png", suffixes=(".png",))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --png a file name ending in .png, got 'x.txt'
    >>> check_output_file("no/such/dir/x.ckpt", "--checkpoint")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --checkpoint in an existing directory, got 'no/such/dir/x.ckpt' (no directory 'no/such/dir')
    >>> check_output_file(d, "--checkpoint")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --checkpoint a file, got '...' (a directory)
    """
    text = os.fspath(path)
    if not text.strip():
        raise ConfigError(f"expected {flag} a file name, got {text!r}")
    p = Path(text)
    if suffixes and p.suffix.lower() not in suffixes:
        listed = ", ".join(suffixes[:-1]) + (" or " if len(suffixes) > 1 else "") + suffixes[-1]
        raise ConfigError(f"expected {flag} a file name ending in {listed}, got {text!r}")
    if p.is_dir():
        raise ConfigError(f"expected {flag} a file, got {text!r} (a directory)")
    kind = special_file_kind(p)
    if kind is not None:
        raise ConfigError(f"expected {flag} a regular file or a new one, got {text!r} ({kind})")
    parent = p.parent
    if not parent.exists():
        raise ConfigError(f"expected {flag} in an existing directory, got {text!r} (no directory {str(parent)!r})")
    if not parent.is_dir():
        raise ConfigError(f"expected {flag} in an existing directory, got {text!r} ({str(parent)!r} is not a directory)")
    if p.exists() and not os.access(p, os.W_OK):
        raise ConfigError(f"expected {flag} a writable file, got {text!r} (read-only)")
    _probe(parent, flag, text)
    return p


def check_output_dir(path: str | os.PathLike[str], flag: str) -> Path:
    """Check that ``path`` is, or can be made, a writable directory, before any work.

    The directory (and missing parents) is created here, as the command would.

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> check_output_dir(d / "new" / "out", "--out").is_dir()
    True
    >>> _ = (d / "afile").write_text("x")
    >>> check_output_dir(d / "afile", "--out")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --out a directory, got '.../afile' (an existing file)
    """
    text = os.fspath(path)
    if not text.strip():
        raise ConfigError(f"expected {flag} a directory, got {text!r}")
    p = Path(text)
    if p.exists() and not p.is_dir():
        raise ConfigError(f"expected {flag} a directory, got {text!r} (an existing file)")
    for ancestor in p.parents:
        if ancestor.exists() and not ancestor.is_dir():
            raise ConfigError(f"expected {flag} a directory, got {text!r} ({str(ancestor)!r} is a file)")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"expected {flag} a directory that can be created, got {text!r} ({exc.strerror})") from None
    _probe(p, flag, text)
    return p


def check_map_objects(map_path: str | None, objects_path: str | None) -> None:
    """``--map`` needs ``--objects`` (the objects of that map).

    >>> check_map_objects(None, None); check_map_objects("m.txt", "o.toml")
    >>> check_map_objects("m.txt", None)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --objects with --map (a map's letters are defined by its objects file), got --map 'm.txt' alone
    """
    if map_path is not None and objects_path is None:
        raise ConfigError("expected --objects with --map (a map's letters are defined by its objects file), "
                          f"got --map {map_path!r} alone")


#: Integer options stay below this, so that NumPy and the compiled kernels (int64) can hold them.
INT_LIMIT = 2**62


def int_at_least(low: int) -> Any:
    """An argparse ``type`` for integers ``>= low`` (and ``< 2**62``): a bad value is argparse's one-line error.

    >>> int_at_least(0)("3"), int_at_least(1).number_kind
    (3, <class 'int'>)
    >>> int_at_least(0)("-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer >= 0, got '-1'
    >>> int_at_least(1)(str(2**63))
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer >= 1 and < 2**62, got '9223372036854775808'
    """
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
        if value >= INT_LIMIT:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low} and < 2**62, got {text!r}")
        return value

    parse.number_kind = int     # type: ignore[attr-defined]  # read by the CLI fuzz test
    parse.__name__ = f"int_at_least_{low}"
    return parse


def progress_enabled(args: argparse.Namespace) -> bool:
    """The one progress switch: progress on stderr unless ``--json`` or ``--no-progress``.

    >>> progress_enabled(argparse.Namespace(json=True)), progress_enabled(argparse.Namespace(no_progress=False))
    (False, True)
    """
    return not (getattr(args, "json", False) or getattr(args, "format", None) == "json"
                or getattr(args, "no_progress", False))


def quiet_libraries() -> None:
    """Silence the model loaders' own progress bars and logs ("Loading weights ...").

    Called when progress is off, before an embedding model is loaded.
    """
    os.environ["HF_HUB_DISABLE_PROGRESS_BARS"] = "1"
    os.environ["TRANSFORMERS_VERBOSITY"] = "error"
    os.environ["TRANSFORMERS_NO_ADVISORY_WARNINGS"] = "1"
    for name in ("transformers", "huggingface_hub"):
        module = sys.modules.get(name)
        if module is None:
            continue
        utils = getattr(module, "utils", None)
        logging = getattr(utils, "logging", None)
        for attr, args in (("set_verbosity_error", ()), ("disable_progress_bar", ())):
            fn = getattr(logging, attr, None) or getattr(utils, attr, None)
            if callable(fn):
                fn(*args)


class _Status:
    text = ""


@contextlib.contextmanager
def working(label: str, enabled: bool, *, delay: float = 1.0) -> Iterator[_Status]:
    """Show ``label: <status> (N s)`` on stderr, refreshed every second, once the work takes ``delay`` s.

    For work without a natural count (a Spot translation, parsing a large map); the
    caller may set ``status.text``. Nothing is shown when ``enabled`` is false or the
    work ends within ``delay``; otherwise a final ``label: done after N s`` line is left,
    or, when the work raised, the status is erased so that the error line stands alone.

    >>> with working("compile", False) as status:
    ...     status.text = "residuals"
    """
    status = _Status()
    if not enabled:
        yield status
        return
    stream, stop, began = sys.stderr, threading.Event(), time.perf_counter()
    shown = threading.Event()

    def tick() -> None:
        if stop.wait(delay):
            return
        while True:
            shown.set()
            detail = f" {status.text}" if status.text else ""
            with contextlib.suppress(Exception):
                stream.write(f"\r{label}:{detail} ({time.perf_counter() - began:.0f} s)\033[K")
                stream.flush()
            if stop.wait(1.0):
                return

    thread = threading.Thread(target=tick, daemon=True)
    thread.start()
    failed = False
    try:
        yield status
    except BaseException:
        failed = True
        raise
    finally:
        stop.set()
        thread.join()
        if shown.is_set():
            # done: leave a final line; failed: erase the status, so the error line stands alone
            end = "\r\033[K" if failed else f"\r{label}: done after {time.perf_counter() - began:.0f} s\033[K\n"
            with contextlib.suppress(Exception):
                stream.write(end)
                stream.flush()


def print_json(value: Any, indent: int | None = 1) -> None:
    """Strict JSON of ``value`` on stdout, with a final newline.

    >>> print_json({"ratio": float("nan")}, indent=None)
    {"ratio": null}
    """
    sys.stdout.write(jsonio.dumps(value, indent=indent) + "\n")
