"""benchmarks/throughput.py fails when the task generator fails, unless --allow-fallback."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

import homegrid
import ltlaux.generation.generate
from ltlaux.errors import GenerationError

SCRIPT = pathlib.Path(__file__).resolve().parents[3] / "benchmarks" / "throughput.py"


@pytest.fixture()
def throughput():
    spec = importlib.util.spec_from_file_location("throughput_benchmark", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture()
def broken_generator(monkeypatch):
    def fail(*args, **kwargs):
        raise GenerationError("expected a working generator, got a test double")

    monkeypatch.setattr(ltlaux.generation.generate, "generate_auxiliary_tasks", fail)


def test_generator_failure_fails_the_benchmark_by_default(throughput, broken_generator):
    with pytest.raises(GenerationError, match="^expected a working generator, got a test double$"):
        throughput.aux_tasks(homegrid.make(), 20)
    with pytest.raises(GenerationError):
        throughput.main(["--quick", "--repeats", "1"])


def test_allow_fallback_uses_random_tasks_and_says_so(throughput, broken_generator):
    tasks, source, fallback = throughput.aux_tasks(homegrid.make(), 20, allow_fallback=True)
    assert fallback is True and len(tasks) == 20 and len(set(tasks)) == 20
    assert source == ("FALLBACK (--allow-fallback): random sequential 6-object tasks, the generator failed: "
                      "GenerationError: expected a working generator, got a test double")


def test_working_generator_is_used(throughput):
    from ltlaux.generation.embeddings import HashingEncoder

    real = ltlaux.generation.generate.generate_auxiliary_tasks
    calls = []

    def fast(*args, **kwargs):       # the hashing encoder keeps the test fast (no MiniLM)
        calls.append(kwargs)
        return real(*args, **{**kwargs, "encoder": HashingEncoder()})

    mp = pytest.MonkeyPatch()
    mp.setattr(ltlaux.generation.generate, "generate_auxiliary_tasks", fast)
    try:
        tasks, source, fallback = throughput.aux_tasks(homegrid.make(), 5)
    finally:
        mp.undo()
    assert fallback is False and len(tasks) == 5 and calls
    assert source == "TaskExplore (ltlaux.generate_auxiliary_tasks, seed 0)"
