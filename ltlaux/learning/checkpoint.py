"""Atomic, versioned, checksummed checkpoint files.

A checkpoint is one file::

    magic b"LTLAUXCK" | format version (uint32 LE) | payload length (uint64 LE)
    | SHA-256 of the payload (32 bytes) | payload

where the payload is a NumPy ``.npz`` archive (no pickles) of named arrays plus one
JSON document of metadata. Writing is atomic: the bytes go to a temporary file in the
same directory, which is flushed and ``fsync``-ed, renamed over the target with
``os.replace`` and the directory is ``fsync``-ed. A crash at any moment therefore
leaves either the previous checkpoint or the new one, never a mix (a stale temporary
``.<name>.tmp.<random>`` file may remain; it is never read; the writer is
:func:`ltlaux._atomic.atomic_write`). Reading checks the magic,
the version, the length (truncation) and the checksum (corruption) and raises
:class:`ltlaux.errors.CheckpointError` with the reason. Loading a checkpoint never runs
code: the archive is read with ``allow_pickle=False``, and a payload that holds a pickle
anyway (an object array, a byte array that starts like a pickle, a deep checkpoint of an
older release whose environments were pickled) is refused before anything is unpickled.

>>> import tempfile, pathlib
>>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "bank.ckpt"
>>> write_checkpoint(path, {"q": np.arange(3.0)}, {"step": 7})
>>> arrays, meta = read_checkpoint(path)
>>> arrays["q"].tolist(), meta["step"]
([0.0, 1.0, 2.0], 7)
>>> _ = path.write_bytes(path.read_bytes()[:-5])
>>> read_checkpoint(path)   # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ltlaux.errors.CheckpointError: expected ... payload bytes, got ... in .../bank.ckpt (truncated file)
>>> tmp.cleanup()
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import struct
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ltlaux._atomic import atomic_write
from ltlaux.errors import CheckpointError

__all__ = ["MAGIC", "FORMAT_VERSION", "checkpoint_path", "jsonable_rng_state", "read_checkpoint", "rng_from",
           "write_checkpoint"]

MAGIC = b"LTLAUXCK"
#: Bump when the payload's layout changes; readers refuse other versions.
FORMAT_VERSION = 1
_HEADER = struct.Struct("<8sIQ32s")
_META = "__meta__"


def checkpoint_path(path: object) -> Path:
    """``path`` as a :class:`~pathlib.Path`, or a ``CheckpointError`` if it is not a path.

    >>> checkpoint_path("run.ckpt").name
    'run.ckpt'
    """
    if not isinstance(path, (str, os.PathLike)):
        raise CheckpointError(f"expected a checkpoint path (str or os.PathLike), got {type(path).__name__}")
    return Path(path)


_path = checkpoint_path   # the former private name

#: The first bytes of a pickle (protocols 2 to 5): no array of a checkpoint may start so.
_PICKLE_HEADS = tuple(bytes([0x80, v]) for v in (2, 3, 4, 5))
#: Kinds of checkpoint that older releases wrote with pickled objects inside; never loaded.
_PICKLED_KINDS = {"ltlaux.deep.DeepTrainer": "a deep checkpoint of an older release, whose environments are pickled"}


def jsonable_rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """A PCG64 ``Generator``'s state as JSON (what :func:`rng_from` reads back).

    >>> state = jsonable_rng_state(np.random.default_rng(1)); state["bit_generator"]
    'PCG64'
    >>> float(rng_from(state, "x").random()) == float(np.random.default_rng(1).random())
    True
    """
    state = rng.bit_generator.state
    if state.get("bit_generator") != "PCG64":
        from ltlaux.errors import ConfigError

        raise ConfigError(f"expected a PCG64 generator, got {state.get('bit_generator')}")
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in state.items()}


def rng_from(state: Any, where: str) -> np.random.Generator:
    """The ``Generator`` of a :func:`jsonable_rng_state` record, or a ``CheckpointError`` naming ``where``.

    >>> rng_from({"bit_generator": "MT19937"}, "run.ckpt")
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a PCG64 generator state, got ValueError: ... in run.ckpt
    """
    rng = np.random.Generator(np.random.PCG64())
    try:
        rng.bit_generator.state = state
    except (TypeError, ValueError, KeyError) as exc:
        raise CheckpointError(f"expected a PCG64 generator state, got {type(exc).__name__}: {exc} in {where}") from None
    return rng


def _encode(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> bytes:
    if _META in arrays:
        raise CheckpointError(f"expected array names other than the reserved {_META!r}, got {_META!r}")
    buffer = io.BytesIO()
    blob = np.frombuffer(json.dumps(meta, sort_keys=True, allow_nan=False).encode("utf-8"), dtype=np.uint8)
    np.savez(buffer, **{_META: blob}, **{k: np.asarray(v) for k, v in arrays.items()})
    payload = buffer.getvalue()
    return _HEADER.pack(MAGIC, FORMAT_VERSION, len(payload), hashlib.sha256(payload).digest()) + payload


def write_checkpoint(path: str | os.PathLike[str], arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Write ``arrays`` and JSON-able ``meta`` to ``path`` atomically (see the module doc).

    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d) / "bank.ckpt"
    ...     write_checkpoint(path, {"q": np.zeros((2, 3))}, {"step": 0})
    ...     write_checkpoint(path, {"q": np.ones((2, 3))}, {"step": 1})     # replaces it
    ...     print(path.read_bytes()[:8], sorted(p.name for p in pathlib.Path(d).iterdir()))
    ...     print(read_checkpoint(path)[1])
    b'LTLAUXCK' ['bank.ckpt']
    {'step': 1}
    >>> write_checkpoint("unused.ckpt", {"__meta__": np.zeros(1)}, {})
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected array names other than the reserved '__meta__', got '__meta__'
    """
    path = _path(path)
    atomic_write(path, _encode(arrays, meta))


def read_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read and verify a checkpoint; return ``(arrays, meta)``.

    Raises :class:`CheckpointError` if the file is missing, is not a checkpoint, has
    another format version, is truncated or fails its checksum.

    >>> import tempfile, pathlib
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "bank.ckpt"
    >>> write_checkpoint(path, {"q": np.arange(4.0)}, {"step": 3})
    >>> read_checkpoint(path)[0]["q"].tolist()
    [0.0, 1.0, 2.0, 3.0]
    >>> data = bytearray(path.read_bytes()); data[-1] ^= 0xFF; _ = path.write_bytes(bytes(data))
    >>> read_checkpoint(path)
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected payload checksum ..., got ... in .../bank.ckpt (corrupted file)
    >>> read_checkpoint(7)
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a checkpoint path (str or os.PathLike), got int
    >>> tmp.cleanup()
    """
    path = _path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CheckpointError(f"expected a readable checkpoint file, got {type(exc).__name__}: {exc.strerror} in {path}") from None
    if len(data) < _HEADER.size:
        raise CheckpointError(f"expected a header of {_HEADER.size} bytes, got {len(data)} in {path} (truncated file)")
    magic, version, length, digest = _HEADER.unpack_from(data)
    if magic != MAGIC:
        raise CheckpointError(f"expected an ltlaux checkpoint (magic {MAGIC!r}), got {magic!r} in {path}")
    if version != FORMAT_VERSION:
        raise CheckpointError(f"expected checkpoint format version {FORMAT_VERSION}, got {version} in {path}")
    payload = data[_HEADER.size:]
    if len(payload) != length:
        raise CheckpointError(f"expected {length} payload bytes, got {len(payload)} in {path} (truncated file)")
    actual = hashlib.sha256(payload).digest()
    if actual != digest:
        raise CheckpointError(
            f"expected payload checksum {digest.hex()[:16]}..., got {actual.hex()[:16]}... in {path} (corrupted file)"
        )
    try:
        with np.load(io.BytesIO(payload), allow_pickle=False) as archive:
            arrays = {k: archive[k] for k in archive.files}
        meta = json.loads(arrays.pop(_META).tobytes().decode("utf-8"))
    except ValueError as exc:
        if "allow_pickle" in str(exc):
            raise CheckpointError(f"expected a checkpoint without pickled objects, got an object array (a pickle) in "
                                  f"{path}; it was not loaded") from None
        raise CheckpointError(f"expected a readable checkpoint payload, got {type(exc).__name__}: {exc} in {path}") from None
    except (KeyError, OSError, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        raise CheckpointError(f"expected a readable checkpoint payload, got {type(exc).__name__}: {exc} in {path}") from None
    _refuse_pickles(arrays, meta, path)
    return arrays, meta


def _refuse_pickles(arrays: dict[str, np.ndarray], meta: Any, path: Path) -> None:
    """A checkpoint never holds a pickle: refuse the kinds older releases pickled into, and
    any byte array that starts like one (nothing of it is unpickled, here or anywhere)."""
    kind = meta.get("kind") if isinstance(meta, dict) else None
    if kind in _PICKLED_KINDS:
        raise CheckpointError(f"expected a checkpoint without pickled objects, got {_PICKLED_KINDS[kind]} (kind {kind}) "
                              f"in {path}; it was not loaded (train the run again)")
    for name, array in arrays.items():
        if array.dtype == np.uint8 and array.ndim == 1 and bytes(array[:2].tobytes()) in _PICKLE_HEADS:
            raise CheckpointError(f"expected a checkpoint without pickled objects, got array {name!r} that holds a "
                                  f"pickle in {path}; it was not loaded")
