"""Smoke test of ``benchmarks/describe.py``: every text source runs and the table renders.

The generated sources come from a chat-completions server on 127.0.0.1 that answers with
the object's zone (fast and telling; the local model's numbers are in docs/context.md).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import homegrid
from tests.ltlaux.generation.chat_server import serve

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "describe.py"


def _answer(body):
    zone = {o.name.replace("_", " "): o.zone for o in homegrid.load_house().catalogue}
    prompt = body["messages"][-1]["content"]
    name = prompt.split('"')[1]
    where = f" It is found in the {zone[name].replace('_', ' ')}." if "found" in prompt else ""
    text = f"A {name}.{where}"
    return 200, json.dumps({"choices": [{"message": {"content": text}}]}).encode()


def test_every_source_on_the_builtin_house(tmp_path) -> None:
    with serve(_answer) as server:
        run = subprocess.run([sys.executable, str(SCRIPT), "--houses", "builtin", "--seeds", "1", "--n", "5",
                              "--json", "--describer", "openai", "--endpoint", server.url, "--model", "zone",
                              "--cache-dir", str(tmp_path)],
                             capture_output=True, text=True, timeout=300, cwd=ROOT)
        assert run.returncode == 0, run.stderr
        assert len(server.seen) == 2 * 44
    result = json.loads(run.stdout)
    rows = {r["source"]: r for r in result["rows"]}
    assert list(rows) == ["names", "descriptions", "generated", "generated-where"]
    assert result["settings"]["prompts"]["generated-where"].startswith('Describe the object "{name}"')
    assert rows["generated"]["generation_seconds"] >= 0 and rows["names"]["generation_seconds"] is None
    assert rows["generated"]["descriptions"]["fridge"] == "A fridge."
    # a description that names the zone clusters by zone far better than one that does not
    assert rows["generated-where"]["ari_median"] > rows["generated"]["ari_median"] + 0.3, \
        (rows["generated-where"]["ari_median"], rows["generated"]["ari_median"])
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        import describe as bench  # benchmarks/describe.py
    finally:
        sys.path.remove(str(SCRIPT.parent))
    table = bench.markdown(result).splitlines()
    assert table[0].startswith("| house | text | ARI median (min) |") and len(table) == 2 + 4
