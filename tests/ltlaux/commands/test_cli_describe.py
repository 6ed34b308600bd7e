"""``ltlaux describe`` and ``ltlaux generate --describe``.

The local model runs on a three-object file (slow); the command-line plumbing with a
server is tested against chat-completions servers on 127.0.0.1 that this module starts.
"""

from __future__ import annotations

import json
import re

import pytest

import homegrid
from homegrid.objects_file import parse_objects_file
from ltlaux.cli import main
from tests.ltlaux.generation.chat_server import free_port, serve

UNDESCRIBED = """walls = [[1, 1, 2, 1]]

[zones]
k = "kitchen"
b = "bathroom"

[[object]]
name = "fridge"
letter = "F"
zone = "kitchen"

[[object]]
name = "bath_towel"
letter = "T"
zone = "bathroom"
description = ""

[[object]]
name = "doormat"
zone = "bathroom"
description = "Written by hand."
cells = [[2, 3]]
"""


def _undescribed_house() -> str:
    """The built-in house's objects file with every description removed."""
    text = homegrid.default_objects_path().read_text(encoding="utf-8")
    return re.sub(r"(?m)^description = .*\n", "", text)


def _zone_answer() -> object:
    """A server that answers with the object's zone (read from the built-in house): fast and telling."""
    zone = {o.name.replace("_", " "): o.zone for o in homegrid.load_house().catalogue}

    def answer(body):
        name = body["messages"][-1]["content"].split('"')[1]
        text = f"A {name} is an object of the {zone[name].replace('_', ' ')}."
        return 200, json.dumps({"choices": [{"message": {"role": "assistant", "content": text}}]}).encode()
    return answer


@pytest.mark.slow
def test_describe_writes_the_same_format_and_the_second_run_is_cached(tmp_path, capsys) -> None:
    src, out, cache = tmp_path / "in.toml", tmp_path / "out.toml", tmp_path / "cache"
    src.write_text(UNDESCRIBED)
    args = ["describe", "--objects", str(src), "--out", str(out), "--cache-dir", str(cache), "--threads", "1",
            "--prompt", "where", "--max-tokens", "32"]
    assert main([*args, "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""                                    # --json: no progress bar
    summary = json.loads(captured.out)
    assert (summary["objects"], summary["generated"], summary["cache_hits"]) == (3, 3, 0)
    assert summary["model"].startswith("SmolLM2-135M-Instruct.Q4_1.gguf@")
    text = out.read_text()
    head = text.splitlines()[:3]
    assert head[0] == f"# Descriptions written by a language model (ltlaux describe) for {src}."
    assert head[1] == f"# model: {summary['model']}"
    assert head[2] == '# prompt: "Describe the object \\"{name}\\" in two sentences: what it is, and in which ' \
                      'room or place it is usually found."'
    new, old = parse_objects_file(text), parse_objects_file(UNDESCRIBED, require_descriptions=False)
    assert (new.zones, new.walls) == (old.zones, old.walls)
    for a, b in zip(new.entries, old.entries, strict=True):
        assert (a.name, a.letter, a.zone, a.cells) == (b.name, b.letter, b.zone, b.cells)
        assert len(a.description.split()) >= 5 and a.description != b.description
    assert "fridge" in new.entries[0].description.lower()
    before = out.read_bytes()
    assert main(args) == 0
    lines = capsys.readouterr().out.splitlines()
    assert re.fullmatch(r"described 3 objects with SmolLM2\S+: 0 generated, 3 from the cache \(\d+\.\d s\)", lines[0])
    assert lines[1] == f"wrote {out}" and out.read_bytes() == before


def test_unreachable_server_is_one_line_and_writes_nothing(tmp_path, capsys) -> None:
    src, out = tmp_path / "in.toml", tmp_path / "out.toml"
    src.write_text(UNDESCRIBED)
    out.write_text("kept")
    port = free_port()
    code = main(["describe", "--objects", str(src), "--out", str(out), "--describer", "openai", "--endpoint",
                 f"http://127.0.0.1:{port}/v1", "--model", "m", "--retries", "1", "--no-cache"])
    err = capsys.readouterr().err
    assert code == 2 and out.read_text() == "kept"
    assert err == (f"ltlaux describe: error: expected an OpenAI-compatible server answering at "
                   f"http://127.0.0.1:{port}/v1/chat/completions, got ConnectionRefusedError after 2 attempts\n")


def test_malformed_answer_is_one_line_and_writes_nothing(tmp_path, capsys) -> None:
    src, out, cache = tmp_path / "in.toml", tmp_path / "out.toml", tmp_path / "cache"
    src.write_text(UNDESCRIBED)
    with serve(lambda body: (200, b'{"choices": [{"message": {"content": ')) as server:
        code = main(["describe", "--objects", str(src), "--out", str(out), "--describer", "openai",
                     "--endpoint", server.url, "--model", "m", "--cache-dir", str(cache)])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists() and not list(cache.rglob("*.json"))
    assert err == ("ltlaux describe: error: expected a chat-completions JSON answer, got invalid JSON "
                   f"'{{\"choices\": [{{\"message\": {{\"content\":' from {server.url}/chat/completions\n")


@pytest.mark.parametrize("extra, message", [
    (["--prompt", "no field"], "expected a prompt template with {name} (and optionally {others}), or one of "
                               "default, where, got 'no field'"),
    (["--describer", "openai"], "expected --endpoint URL and --model NAME with --describer openai, got none"),
    (["--endpoint", "http://127.0.0.1:9"], "expected --endpoint only with --describer openai, got --describer local"),
    (["--describer", "openai", "--endpoint", "127.0.0.1:9", "--model", "m"],
     "expected an http:// or https:// endpoint, got '127.0.0.1:9'"),
    (["--model", "no/such.gguf"], "expected a .gguf model file, got 'no/such.gguf'"),
])
def test_bad_options_exit_2_before_any_model_call(extra, message, tmp_path, capsys) -> None:
    out = tmp_path / "out.toml"
    assert main(["describe", "--out", str(out), *extra]) == 2
    assert capsys.readouterr().err == f"ltlaux describe: error: {message}\n"
    assert not out.exists()


def test_bad_output_paths(tmp_path, capsys) -> None:
    src = tmp_path / "in.toml"
    src.write_text(UNDESCRIBED)
    assert main(["describe", "--objects", str(src), "--out", str(tmp_path / "out.txt")]) == 2
    assert "expected --out a file name ending in .toml" in capsys.readouterr().err
    assert main(["describe", "--objects", str(src), "--out", str(src)]) == 2
    assert capsys.readouterr().err == f"ltlaux describe: error: expected --out another file than --objects, got {str(src)!r} for both\n"


def test_generate_describe_runs_the_describer_first(tmp_path, capsys) -> None:
    src, cache = tmp_path / "house.toml", tmp_path / "cache"
    src.write_text(_undescribed_house())
    args = ["generate", "F(fridge & F stove)", "--n", "3", "--encoder", "hashing", "--no-progress",
            "--map", str(homegrid.default_map_path()), "--objects", str(src), "--explore-steps", "2000",
            "--describe", "--describer", "openai", "--llm", "m", "--cache-dir", str(cache)]
    with serve(_zone_answer()) as server:
        assert main([*args, "--endpoint", server.url, "--json"]) == 0
        first = json.loads(capsys.readouterr().out)
        assert len(server.seen) == 44
        assert main([*args, "--endpoint", server.url]) == 0
        text = capsys.readouterr().out
        assert len(server.seen) == 44                               # the second run asks nothing
    assert first["config"]["context"] == "hybrid"
    assert first["config"]["described"]["generated"] == 44 and first["config"]["described"]["cache_hits"] == 0
    assert len(first["tasks"]) == 3 and first["same_zone"]["fraction"] == 1.0
    assert text.splitlines()[0].endswith(": 0 generated, 44 from the cache")


def test_generate_describe_with_descriptions_context(tmp_path, capsys) -> None:
    src = tmp_path / "house.toml"
    src.write_text(_undescribed_house())
    with serve(_zone_answer()) as server:
        code = main(["generate", "F(fridge & F stove)", "--n", "4", "--encoder", "hashing", "--json",
                     "--objects", str(src), "--describe", "--describer", "openai", "--endpoint", server.url,
                     "--llm", "m", "--no-cache"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["config"]["context"] == "descriptions"
    assert data["same_zone"]["fraction"] == 1.0      # every description names its zone: all swaps stay in it


@pytest.mark.parametrize("extra, got", [(["--context", "names"], "--context names"),
                                        (["--context", "experience"], "--context experience"),
                                        (["--source", "masked"], "--source masked")])
def test_generate_describe_needs_a_context_that_reads_descriptions(extra, got, capsys) -> None:
    assert main(["generate", "F fridge", "--describe", "--encoder", "hashing", *extra]) == 2
    assert capsys.readouterr().err == ("ltlaux generate: error: expected --describe with --context descriptions or "
                                       f"hybrid (the others read no description), got {got}\n")


def test_generate_without_describe_refuses_missing_descriptions(tmp_path, capsys) -> None:
    src = tmp_path / "in.toml"
    src.write_text(UNDESCRIBED)
    assert main(["generate", "F fridge", "--objects", str(src), "--encoder", "hashing"]) == 2
    assert "expected key 'description' in object 1" in capsys.readouterr().err
