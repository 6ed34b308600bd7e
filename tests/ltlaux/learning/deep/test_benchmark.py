"""benchmarks/deep.py runs its throughput part and prints strict JSON."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[4]


def test_throughput_part_runs_and_writes_strict_json(capsys) -> None:
    spec = importlib.util.spec_from_file_location("deep_benchmark", ROOT / "benchmarks" / "deep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--parts", "throughput", "--json", "--throughput-steps", "200", "--updates", "3",
                        "--repeats", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    t, c = out["throughput"], out["relabel_costs"]
    assert t["tasks"] == 21 and t["automaton_states"] == c["automaton_states"] == 116
    assert t["relabelled_per_s"] > t["env_steps_per_s"] > 0 and c["transitions"] == 200
