"""The first example of docs/deep.md runs (with a smaller budget) and means what it says."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[4]


def test_the_docs_example_runs() -> None:
    text = (ROOT / "docs" / "deep.md").read_text(encoding="utf-8")
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    assert "steps=30_000" in block
    namespace: dict = {}
    exec(block.replace("steps=30_000", "steps=1_200"), namespace)
    run = namespace["run"]
    assert run.learner == "deep" and run.steps == 1_200 and len(run.tasks) == 21 and run.bank.num_states == 35
    assert run.optimal_steps[0] == 7 and run.stats["relabelled"] == 1_200 * 35
    assert namespace["act"](env_obs(namespace), 0) in range(4)


def env_obs(namespace: dict) -> int:
    return namespace["env"].reset(seed=0)[0]
