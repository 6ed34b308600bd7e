"""Envs that fail on purpose, registered on import (``--env tests.ltlaux.envs.flaky:Flaky-v0``)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym


class Flaky(gym.Env):
    """A corridor of 6 cells whose ``step`` raises after ``fail_after`` steps (a lost sensor)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, fail_after: int = 1500, fail_reset: bool = False) -> None:
        self.observation_space = gym.spaces.Discrete(6)
        self.action_space = gym.spaces.Discrete(2)
        self.fail_after, self.fail_reset, self.steps, self.cell = fail_after, fail_reset, 0, 0

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        if self.fail_reset and self.steps > 0:
            raise OSError("camera unplugged")
        self.cell = 0
        return 0, {"propositions": ()}

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        self.steps += 1
        if self.steps > self.fail_after:
            raise RuntimeError("sensor lost")
        self.cell = min(5, max(0, self.cell + (1 if int(action) else -1)))
        return self.cell, 0.0, False, False, {"propositions": ("goal",) if self.cell == 5 else ()}


if "Flaky-v0" not in gym.registry:
    gym.register("Flaky-v0", entry_point=Flaky, max_episode_steps=50)
