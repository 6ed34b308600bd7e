"""Checkpoint files: round trip, truncation, corruption, versions, and 20 SIGKILLs."""

from __future__ import annotations

import os
import re
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

from ltlaux.errors import CheckpointError
from ltlaux.learning.checkpoint import FORMAT_VERSION, MAGIC, read_checkpoint, write_checkpoint
from tests.strategies import learn_bits, learn_cut_points


def _write(tmp_path: Path) -> Path:
    path = tmp_path / "c.ckpt"
    write_checkpoint(path, {"q": np.linspace(0, 1, 1000).reshape(10, 100), "n": np.arange(5)}, {"step": 3, "k": ["a"]})
    return path


def test_round_trip(tmp_path):
    path = _write(tmp_path)
    arrays, meta = read_checkpoint(path)
    assert meta == {"step": 3, "k": ["a"]}
    assert np.array_equal(arrays["q"], np.linspace(0, 1, 1000).reshape(10, 100))
    assert arrays["n"].tolist() == [0, 1, 2, 3, 4]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no temporary left


def test_missing_file(tmp_path):
    path = tmp_path / "nope.ckpt"
    with pytest.raises(CheckpointError, match=re.escape(
            f"expected a readable checkpoint file, got FileNotFoundError: No such file or directory in {path}")):
        read_checkpoint(path)


def test_not_a_checkpoint(tmp_path):
    path = tmp_path / "x.ckpt"
    path.write_bytes(b"hello world, this is not a checkpoint at all" * 2)
    with pytest.raises(CheckpointError, match=re.escape(
            f"expected an ltlaux checkpoint (magic b'LTLAUXCK'), got b'hello wo' in {path}")):
        read_checkpoint(path)


def test_other_version(tmp_path):
    path = _write(tmp_path)
    data = bytearray(path.read_bytes())
    struct.pack_into("<I", data, len(MAGIC), FORMAT_VERSION + 1)
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=re.escape(
            f"expected checkpoint format version {FORMAT_VERSION}, got {FORMAT_VERSION + 1} in {path}")):
        read_checkpoint(path)


def test_truncated_header(tmp_path):
    path = _write(tmp_path)
    path.write_bytes(path.read_bytes()[:20])
    with pytest.raises(CheckpointError, match=re.escape(f"expected a header of 52 bytes, got 20 in {path} (truncated file)")):
        read_checkpoint(path)


@settings(max_examples=25)
@given(cut=learn_cut_points())
def test_truncated_anywhere_is_detected(tmp_path_factory, cut):
    path = _write(tmp_path_factory.mktemp("t"))
    data = path.read_bytes()
    path.write_bytes(data[: int(cut * len(data))])
    with pytest.raises(CheckpointError, match=r"\(truncated file\)$"):
        read_checkpoint(path)


@settings(max_examples=25)
@given(where=learn_cut_points(), bit=learn_bits())
def test_any_flipped_bit_is_detected(tmp_path_factory, where, bit):
    path = _write(tmp_path_factory.mktemp("c"))
    data = bytearray(path.read_bytes())
    i = int(where * len(data))
    data[i] ^= 1 << bit
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError):
        read_checkpoint(path)


def test_corrupted_payload_message(tmp_path):
    path = _write(tmp_path)
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=r"^expected payload checksum [0-9a-f]{16}\.\.\., got [0-9a-f]{16}\.\.\. in "
                       + re.escape(str(path)) + r" \(corrupted file\)$"):
        read_checkpoint(path)


_CHILD = r"""
import os, stat, sys, time
from tests.ltlaux.learning.worlds import line_world, LineTask
from ltlaux.learning.trainer import Trainer

# fault injection: a slow disk, so that kills land inside writes as well as between them
real_fsync = os.fsync
def slow_fsync(fd):
    if stat.S_ISREG(os.fstat(fd).st_mode):
        time.sleep(0.06)
    real_fsync(fd)
os.fsync = slow_fsync

path, cells = sys.argv[1], int(sys.argv[2])
trainer = Trainer.create(line_world(cells), LineTask(), [])
if os.path.exists(path):
    trainer = Trainer.load(line_world(cells), path)
first = True
while True:
    trainer.advance(trainer.step + 500)
    trainer.save(path)
    if first:
        print("ready", trainer.step, flush=True)
        first = False
"""

CELLS = 100_000   # a 5 MB checkpoint


@pytest.mark.slow
def test_twenty_sigkills_leave_a_loadable_previous_checkpoint(tmp_path):
    """A training process saving in a loop is SIGKILLed 20 times at random moments; every
    time the checkpoint on disk loads, and it is a state of the uninterrupted run."""
    from tests.ltlaux.learning.worlds import LineTask, line_world
    from ltlaux.learning.trainer import Trainer

    rng = np.random.default_rng(20)
    path = tmp_path / "run.ckpt"
    reference = Trainer.create(line_world(CELLS), LineTask(), [])
    last = -1
    mid_write = 0
    for kill in range(20):
        child = subprocess.Popen([sys.executable, "-c", _CHILD, str(path), str(CELLS)], stdout=subprocess.PIPE)
        assert child.stdout is not None
        ready = child.stdout.readline().split()
        assert ready[0] == b"ready"
        time.sleep(float(rng.uniform(0.0, 0.3)))
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        assert child.returncode == -signal.SIGKILL
        stale = [p for p in tmp_path.iterdir() if p.name.startswith(".run.ckpt.tmp.")]
        mid_write += bool(stale)
        for p in stale:
            p.unlink()
        loaded = Trainer.load(line_world(CELLS), path)             # never raises
        assert loaded.step >= int(ready[1]) > last                 # progress survived the kill
        reference.advance(loaded.step)
        assert np.array_equal(loaded.bank.q_cells, reference.bank.q_cells)
        assert np.array_equal(loaded.state, reference.state) and np.array_equal(loaded.visits, reference.visits)
        assert loaded.rng.bit_generator.state == reference.rng.bit_generator.state
        last = loaded.step
    # the kills landed inside writes (a temporary file was left behind), not only between
    print(f"kills inside a write: {mid_write}/20")
    assert mid_write >= 5, mid_write


def test_a_path_of_the_wrong_type_is_a_checkpoint_error():
    from tests.ltlaux.learning.worlds import line_world
    from ltlaux.learning.trainer import Trainer

    message = "expected a checkpoint path (str or os.PathLike), got int"
    with pytest.raises(CheckpointError, match="^" + re.escape(message) + "$"):
        read_checkpoint(5)
    with pytest.raises(CheckpointError, match="^" + re.escape(message) + "$"):
        write_checkpoint(5, {}, {})
    with pytest.raises(CheckpointError, match="^" + re.escape(message) + "$"):
        Trainer.load(line_world(3), 5)


def test_train_checks_the_checkpoint_path_before_training():
    from ltlaux.learning import train
    from tests.ltlaux.learning.worlds import line_world

    calls = []
    with pytest.raises(CheckpointError, match="^" + re.escape("expected a checkpoint path (str or os.PathLike), got int") + "$"):
        train(line_world(3), "F goal", steps=10**9, checkpoint_path=5, progress=calls.append)
    assert calls == []


# ---- no pickle is ever loaded ----------------------------------------------------------------------


class _Trap:
    """Unpickling this runs code: it writes a file next to the checkpoint."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path(self.marker).write_text, ("unpickled",))


def _framed(path: Path, payload: bytes) -> None:
    """A checkpoint file around ``payload``, with a valid header and checksum (as an attacker would write it)."""
    import hashlib

    header = struct.Struct("<8sIQ32s").pack(MAGIC, FORMAT_VERSION, len(payload), hashlib.sha256(payload).digest())
    path.write_bytes(header + payload)


def _npz(**arrays) -> bytes:
    import io
    import json

    buffer = io.BytesIO()
    meta = np.frombuffer(json.dumps({"kind": "ltlaux.learning.Trainer"}).encode(), dtype=np.uint8)
    np.savez(buffer, __meta__=meta, **arrays)            # np.savez pickles object arrays
    return buffer.getvalue()


@pytest.mark.parametrize("how", ["object array", "pickled bytes", "old deep kind"])
def test_a_crafted_checkpoint_holding_a_pickle_is_refused_before_anything_is_unpickled(tmp_path, how):
    import pickle

    from ltlaux.envs.examples import line_world
    from ltlaux.learning import Trainer

    marker = tmp_path / "ran.txt"
    path = tmp_path / "evil.ckpt"
    if how == "object array":
        _framed(path, _npz(q=np.array([_Trap(str(marker))], dtype=object)))
        message = "expected a checkpoint without pickled objects, got an object array (a pickle) in "
    elif how == "pickled bytes":
        blob = np.frombuffer(pickle.dumps(_Trap(str(marker))), dtype=np.uint8)
        _framed(path, _npz(envs=blob))
        message = "expected a checkpoint without pickled objects, got array 'envs' that holds a pickle in "
    else:
        blob = np.frombuffer(pickle.dumps(_Trap(str(marker))), dtype=np.uint8)
        write_checkpoint(path, {"torch": np.zeros(3, dtype=np.uint8), "envs": blob}, {"kind": "ltlaux.deep.DeepTrainer"})
        message = ("expected a checkpoint without pickled objects, got a deep checkpoint of an older release, "
                   "whose environments are pickled (kind ltlaux.deep.DeepTrainer) in ")
    for load in (read_checkpoint, lambda p: Trainer.load(line_world(3), p)):
        with pytest.raises(CheckpointError) as info:
            load(path)
        assert str(info.value).startswith(message) and "\n" not in str(info.value)
    assert not marker.exists()


def test_no_module_of_the_package_unpickles_or_loads_torch_files_with_code() -> None:
    root = Path(__file__).resolve().parents[3]
    offenders = []
    for path in sorted((root / "ltlaux").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for bad in ("pickle.load", "pickle.loads", "allow_pickle=True", "weights_only=False"):
            if bad in text:
                offenders.append(f"{path.relative_to(root)}: {bad}")
        if "torch.load(" in text and "weights_only=True" not in text:
            offenders.append(f"{path.relative_to(root)}: torch.load without weights_only=True")
    assert offenders == []
