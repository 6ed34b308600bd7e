"""Nothing finished is lost: the paper experiment writes every finished run as it ends.

:func:`~ltlaux.experiments.paper.run_paper` with ``save_to=PATH`` rewrites ``PATH``
(``partial.json`` in the output folder on the command line) atomically after each
finished (condition, seed): the configuration, the auxiliary tasks of every seed and the
records so far (:class:`~ltlaux.experiments.records.RunRecord`, the layout of
``runs.json``). A Ctrl-C, a SIGTERM or a crash keeps them; ``ltlaux experiment paper
--resume DIR`` reads the file back (parsed as JSON, checked, never evaluated) and runs
only what is missing. A run is deterministic in its seed, so the resumed results are
those of an uninterrupted sweep.

>>> import tempfile, pathlib
>>> from ltlaux.experiments.examples import toy_results
>>> r = toy_results()
>>> tasks = {seed: {"ours": ["F(fridge & F sofa)"]} for seed in r.config.seed_list}
>>> with tempfile.TemporaryDirectory() as d:
...     path = pathlib.Path(d) / PARTIAL_NAME
...     write_partial(path, r.config, tasks, r.runs[:3])
...     cfg, aux, runs = read_partial(d)
>>> cfg == r.config, aux == tasks, [(x.condition, x.seed) for x in runs] == [(x.condition, x.seed) for x in r.runs[:3]]
(True, True, True)
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

from ltlaux._atomic import atomic_write
from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.records import RECORD_FORMAT, RunRecord
from ltlaux.jsonio import dumps

__all__ = ["PARTIAL_KIND", "PARTIAL_NAME", "read_partial", "write_partial"]

#: The ``kind`` field of a partial experiment file.
PARTIAL_KIND = "ltlaux-paper-partial"
#: Its name in the output folder.
PARTIAL_NAME = "partial.json"


def write_partial(path: str | Path, cfg: PaperConfig, aux_sets: Mapping[int, Mapping[str, list[str]]],
                  runs: Sequence[RunRecord]) -> None:
    """Replace ``path`` by the experiment so far, in one rename.

    >>> import tempfile, pathlib, json
    >>> from ltlaux.experiments.examples import toy_results
    >>> r = toy_results()
    >>> with tempfile.TemporaryDirectory() as d:
    ...     write_partial(pathlib.Path(d) / PARTIAL_NAME, r.config, {}, r.runs[:1])
    ...     saved = json.loads((pathlib.Path(d) / PARTIAL_NAME).read_text())
    >>> saved["kind"], len(saved["runs"])
    ('ltlaux-paper-partial', 1)
    """
    payload = {"kind": PARTIAL_KIND, "format": RECORD_FORMAT, "config": cfg.to_dict(),
               "aux_sets": {str(seed): dict(sets) for seed, sets in aux_sets.items()},
               "runs": [r.to_json() for r in runs]}
    atomic_write(path, dumps(payload))


def _reject_constant(name: str) -> None:
    raise ValueError(f"{name} is not JSON")


def read_partial(directory: str | Path) -> tuple[PaperConfig, dict[int, dict[str, list[str]]], list[RunRecord]]:
    """The configuration, the auxiliary tasks and the finished runs saved in ``directory``.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     read_partial(d)         # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a partial experiment .../partial.json (written by experiment paper --out DIR), got no such file
    """
    path = Path(directory) / PARTIAL_NAME
    if not path.is_file():
        raise CheckpointError(f"expected a partial experiment {path} (written by experiment paper --out DIR), "
                              "got no such file")
    try:
        data = json.loads(path.read_text(encoding="utf-8"), parse_constant=_reject_constant)
    except (ValueError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"expected JSON in {path}, got {type(exc).__name__}: {exc}") from None
    if not isinstance(data, dict) or data.get("kind") != PARTIAL_KIND:
        got = data.get("kind") if isinstance(data, dict) else type(data).__name__
        raise CheckpointError(f"expected kind {PARTIAL_KIND!r} in {path}, got {got!r}")
    if data.get("format") != RECORD_FORMAT:
        raise CheckpointError(f"expected format {RECORD_FORMAT} in {path}, got {data.get('format')!r}")
    for key, kind in (("config", dict), ("aux_sets", dict), ("runs", list)):
        if not isinstance(data.get(key), kind):
            raise CheckpointError(f"expected {key} a JSON {'object' if kind is dict else 'array'} in {path}, "
                                  f"got {type(data.get(key)).__name__}")
    try:
        cfg = PaperConfig.from_dict(data["config"])
    except (ConfigError, TypeError) as exc:
        raise CheckpointError(f"expected a paper configuration in {path}, got {exc}") from None
    aux: dict[int, dict[str, list[str]]] = {}
    for key, sets in data["aux_sets"].items():
        if not (key.isdigit() and isinstance(sets, dict)
                and all(isinstance(v, list) and all(isinstance(t, str) for t in v) for v in sets.values())):
            raise CheckpointError(f"expected aux_sets of seed -> {{condition: [formula, ...]}} in {path}, "
                                  f"got {key!r}: {sets!r:.80}")
        aux[int(key)] = {str(c): list(v) for c, v in sets.items()}
    if sorted(aux) != sorted(cfg.seed_list):
        raise CheckpointError(f"expected the auxiliary tasks of seeds {cfg.seed_list} in {path}, got {sorted(aux)}")
    runs: list[RunRecord] = []
    seen: set[tuple[str, int]] = set()
    for i, item in enumerate(data["runs"]):
        try:
            record = RunRecord.from_json(item) if isinstance(item, dict) else None
        except (TypeError, ValueError) as exc:
            raise CheckpointError(f"expected a run record at runs[{i}] of {path}, got {type(exc).__name__}: {exc}") \
                from None
        if record is None:
            raise CheckpointError(f"expected a run record at runs[{i}] of {path}, got {type(item).__name__}")
        key = (record.condition, record.seed)
        if record.condition not in cfg.conditions or record.seed not in cfg.seed_list or key in seen:
            what = "twice" if key in seen else "outside the configuration"
            raise CheckpointError(f"expected each (condition, seed) of the configuration once in {path}, got "
                                  f"{key} {what} at runs[{i}]")
        seen.add(key)
        runs.append(record)
    return cfg, aux, runs
