"""The on-disk cache of embeddings and descriptions: one checked JSON file per entry.

:class:`EmbeddingCache` stores one JSON file per (model id, text) holding the vector and
the sha256 of its bytes, and one per (source id, name) for descriptions made by user
callables (see :mod:`ltlaux.generation.descriptions`). An entry that does not parse, names another
model or text, or whose checksum does not match is reported with a
:class:`CacheWarning`, deleted and recomputed; it is never trusted. The encoders of
:mod:`ltlaux.generation.embeddings` (which re-exports these names) go through it.

>>> import tempfile
>>> cache = EmbeddingCache(tempfile.mkdtemp())
>>> cache.get_embedding("m", "a cup") is None
True
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ltlaux import jsonio
from ltlaux._atomic import atomic_write

__all__ = ["CACHE_FORMAT", "CacheWarning", "EmbeddingCache", "default_cache_dir", "digest", "resolve_cache"]

CACHE_FORMAT = 1

class CacheWarning(UserWarning):
    """A cache entry was corrupted (and is being recomputed) or could not be written.

    >>> import tempfile, warnings
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> tmp = tempfile.TemporaryDirectory(); enc = HashingEncoder(cache=tmp.name)
    >>> first = enc.encode(["a cup"])
    >>> _ = enc.cache.embedding_path(enc.model_id, "a cup").write_text("{not json")
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     again = enc.encode(["a cup"])
    >>> [w.category.__name__ for w in caught], enc.calls, bool((again == first).all())
    (['CacheWarning'], 2, True)
    >>> tmp.cleanup()
    """


def default_cache_dir() -> Path:
    """``$LTLAUX_CACHE`` if set, else ``~/.cache/ltlaux``.

    >>> isinstance(default_cache_dir(), Path)
    True
    """
    env = os.environ.get("LTLAUX_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "ltlaux"


def digest(*parts: str) -> str:
    """sha256 hex of the parts, each length-prefixed (so ``("ab", "c")`` and ``("a", "bc")`` differ).

    >>> digest("ab", "c") != digest("a", "bc"), len(digest("x"))
    (True, 64)
    """
    h = hashlib.sha256()
    for part in parts:
        data = part.encode("utf-8")
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


class EmbeddingCache:
    """On-disk store of embeddings keyed by (model id, text) and descriptions keyed by (source id, name).

    Every entry is one JSON file named by the sha256 of its key, written atomically
    (temporary file, then rename) and holding the sha256 of its payload. Reading checks
    the format, the key and the checksum; a bad entry is reported with a
    :class:`CacheWarning`, removed, and treated as missing.

    >>> import tempfile
    >>> cache = EmbeddingCache(tempfile.mkdtemp())
    >>> cache.put_embedding("m", "a fridge", np.array([0.6, 0.8], dtype=np.float32))
    >>> cache.get_embedding("m", "a fridge").tolist()
    [0.6000000238418579, 0.800000011920929]
    >>> cache.get_embedding("other-model", "a fridge") is None
    True
    """

    def __init__(self, directory: str | os.PathLike[str] | None = None) -> None:
        self.directory = Path(directory) if directory is not None else default_cache_dir()
        self._unwritable = False     # after one failed write, the rest are skipped silently

    def __repr__(self) -> str:
        return f"EmbeddingCache({str(self.directory)!r})"

    # -- paths -------------------------------------------------------------------------
    def embedding_path(self, model_id: str, text: str) -> Path:
        """Where the embedding of ``text`` under ``model_id`` is stored."""
        key = digest("embedding", model_id, text)
        return self.directory / "embeddings" / key[:2] / f"{key}.json"

    def description_path(self, source_id: str, name: str) -> Path:
        """Where the description of object ``name`` from source ``source_id`` is stored."""
        key = digest("description", source_id, name)
        return self.directory / "descriptions" / key[:2] / f"{key}.json"

    # -- embeddings --------------------------------------------------------------------
    def get_embedding(self, model_id: str, text: str) -> np.ndarray | None:
        """The cached vector, or ``None`` if missing or corrupted (then reported and removed)."""
        path = self.embedding_path(model_id, text)
        entry = self._read(path)
        if entry is None:
            return None
        try:
            if entry.get("model") != model_id or entry.get("text") != text:
                raise ValueError("entry belongs to another key")
            if entry.get("dtype") != "<f4":
                raise ValueError(f"unexpected dtype {entry.get('dtype')!r}")
            raw = base64.b64decode(entry["data"], validate=True)
            if hashlib.sha256(raw).hexdigest() != entry.get("sha256"):
                raise ValueError("checksum mismatch")
            vec = np.frombuffer(raw, dtype="<f4").astype(np.float32)
            if list(vec.shape) != entry.get("shape"):
                raise ValueError("shape mismatch")
            if not np.all(np.isfinite(vec)):
                raise ValueError("non-finite values")
        except (KeyError, TypeError, ValueError) as exc:
            self._corrupted(path, str(exc))
            return None
        return vec

    def put_embedding(self, model_id: str, text: str, vector: np.ndarray) -> None:
        """Store one vector (1-D) for (model id, text)."""
        raw = np.ascontiguousarray(vector, dtype="<f4").reshape(-1).tobytes()
        entry = {
            "format": CACHE_FORMAT,
            "kind": "embedding",
            "model": model_id,
            "text": text,
            "dtype": "<f4",
            "shape": [len(raw) // 4],
            "data": base64.b64encode(raw).decode("ascii"),
            "sha256": hashlib.sha256(raw).hexdigest(),
        }
        self._write(self.embedding_path(model_id, text), entry)

    # -- descriptions ------------------------------------------------------------------
    def get_description(self, source_id: str, name: str) -> str | None:
        """The cached description of ``name`` from ``source_id``, or ``None``."""
        path = self.description_path(source_id, name)
        entry = self._read(path)
        if entry is None:
            return None
        try:
            if entry.get("source") != source_id or entry.get("name") != name:
                raise ValueError("entry belongs to another key")
            text = entry["description"]
            if not isinstance(text, str):
                raise ValueError("description is not a string")
            if hashlib.sha256(text.encode("utf-8")).hexdigest() != entry.get("sha256"):
                raise ValueError("checksum mismatch")
        except (KeyError, TypeError, ValueError) as exc:
            self._corrupted(path, str(exc))
            return None
        return text

    def put_description(self, source_id: str, name: str, description: str) -> None:
        """Store the description of ``name`` produced by ``source_id``."""
        entry = {
            "format": CACHE_FORMAT,
            "kind": "description",
            "source": source_id,
            "name": name,
            "description": description,
            "sha256": hashlib.sha256(description.encode("utf-8")).hexdigest(),
        }
        self._write(self.description_path(source_id, name), entry)

    # -- files -------------------------------------------------------------------------
    def _read(self, path: Path) -> dict[str, Any] | None:
        try:
            text = path.read_text(encoding="utf-8")
        except (FileNotFoundError, NotADirectoryError):
            return None
        except (OSError, UnicodeDecodeError) as exc:
            self._corrupted(path, f"unreadable ({exc})")
            return None
        try:
            entry = json.loads(text)
        except json.JSONDecodeError as exc:
            self._corrupted(path, f"invalid JSON ({exc.msg} at position {exc.pos})")
            return None
        if not isinstance(entry, dict) or entry.get("format") != CACHE_FORMAT:
            self._corrupted(path, "unknown format")
            return None
        return entry

    def _write(self, path: Path, entry: dict[str, Any]) -> None:
        if self._unwritable:
            return
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(path, jsonio.dumps(entry), durable=False)  # a lost entry is only recomputed
        except OSError as exc:  # a read-only cache must not stop the method; it is reported once
            self._unwritable = True
            warnings.warn(f"ltlaux: could not write the cache in {self.directory} ({exc.strerror or exc}); "
                          "continuing without writing it", CacheWarning, stacklevel=3)

    def _corrupted(self, path: Path, reason: str) -> None:
        warnings.warn(
            f"ltlaux: corrupted cache entry {path} ({reason}); recomputing",
            CacheWarning,
            stacklevel=4,
        )
        try:
            path.unlink(missing_ok=True)
        except OSError:
            pass


def resolve_cache(cache: EmbeddingCache | str | os.PathLike[str] | bool | None) -> EmbeddingCache | None:
    """The cache an encoder's ``cache=`` argument names: ``True`` the default directory, ``False``/``None`` none.

    >>> resolve_cache(False) is None, resolve_cache(True).directory == default_cache_dir()
    (True, True)
    """
    if cache is None or cache is False:
        return None
    if cache is True:
        return EmbeddingCache()
    if isinstance(cache, EmbeddingCache):
        return cache
    return EmbeddingCache(cache)
