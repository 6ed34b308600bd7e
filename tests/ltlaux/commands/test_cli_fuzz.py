"""Hypothesis fuzzes every sub-command in-process: exit 0, 1 (a ``check`` verdict) or 2 with one line, never a traceback.

Arguments are drawn from each sub-command's own argparse actions (every flag, with
numbers, paths under a temporary folder, formulas and traces, plus unknown flags and
stray words). Expensive work is kept small: ``train`` runs at most a few thousand steps,
``generate``/``clusters`` use the hashing encoder, and ``experiment``/``demo`` stop right
after their checks (``run_paper``, ``run_sensitivity`` and ``run_worlds`` are replaced), so their valid cases test everything up
to the first seed. ``CASES`` counts the cases run per command; the module's last test
prints the totals.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import tempfile
from collections import Counter
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlaux.cli import build_parser, main
from tests.ltlaux.generation.chat_server import serve
from tests.strategies import CLI_FORMULAS, CLI_TRACES, cli_numbers, cli_paths

ROOT = Path(tempfile.mkdtemp(prefix="ltlaux-fuzz-"))
(ROOT / "file").write_text("not a checkpoint, map or TOML\n")
(ROOT / "dir").mkdir()
CASES: Counter[str] = Counter()
CODES: Counter[int] = Counter()
FOUND: Counter[str] = Counter()


class _StopAfterChecks(Exception):
    """Raised by the stand-in for run_paper: every check of experiment/demo passed."""


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = dict(sub.choices)
    experiment = out.pop("experiment")
    inner = next(a for a in experiment._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub_parser in inner.choices.items():
        out[f"experiment {name}"] = sub_parser
    return out


PARSERS = _subparsers()


def _value(action: argparse.Action) -> st.SearchStrategy:
    """A value for one option, by its type, choices and name."""
    name = action.dest
    if action.choices:
        return st.sampled_from([*map(str, action.choices), "bogus"])
    kind = getattr(action.type, "number_kind", action.type)
    if kind in (int, float):
        return cli_numbers(kind)
    if name in ("checkpoint", "resume", "warm_start", "png", "plot", "out", "cache_dir", "map", "map_path",
                "objects", "objects_path", "model", "tensorboard"):
        return cli_paths(str(ROOT))
    if name in ("trace",):
        return st.sampled_from(CLI_TRACES)
    if name in ("formula", "aux", "task"):
        return st.sampled_from(CLI_FORMULAS)
    if name == "dask":
        return st.sampled_from(["tcp://127.0.0.1:1", "nonsense", "tcp://:", "http://127.0.0.1:1", "tcp://127.0.0.1:x"])
    if name == "pair":
        return st.sampled_from(["sofa", "bed", "nope", "kitchen_cabinet"])
    if name == "worlds":
        return st.sampled_from(["house", "moon", "craft", "house,taxi", "", ",", "office, doorkey"])
    if name == "craft_map":
        return cli_paths(str(ROOT))
    if name == "env_id":
        return st.sampled_from(["FrozenLake-v1", "CliffWalking-v1", "NoSuchEnv-v0", "nosuchmodule:Env-v0",
                                "CartPole-v1", "tests.ltlaux.envs.flaky:Flaky-v0", ""])
    if name == "env_arg":
        return st.sampled_from(["is_slippery=false", "map_name=9x9", "max_episode_steps=-5", "desc=['SG']",
                                "slippery", "=1", "fail_step=true", "fail_reset=true"])
    if name == "labeller":
        return st.sampled_from(["ltlaux.envs.labelling:frozen_lake_labeller", "ltlaux.envs.toy_text:frozen_lake_places",
                                "tests.ltlaux.commands.labellers:raises", "tests.ltlaux.commands.labellers:ints",
                                "tests.ltlaux.commands.labellers:nothing", "tests.ltlaux.commands.labellers:one",
                                "os:sep", "no_such_module_xyz:f", "x"])
    if name == "wrappers":
        return st.sampled_from(["gymnasium.wrappers:RecordEpisodeStatistics", "ltlaux.envs.minigrid:MinigridState",
                                "os:sep", "x"])
    if name == "conditions":
        return st.sampled_from(["ours", "single", "ours,single", "nope", ",", "baseline1, baseline2"])
    return st.sampled_from(["x", "", "F fridge", "1"])


def _option(action: argparse.Action) -> st.SearchStrategy:
    flag = st.sampled_from(action.option_strings)
    if action.nargs == 0:
        return flag.map(lambda f: [f])
    count = action.nargs if isinstance(action.nargs, int) else 1
    return st.tuples(flag, st.lists(_value(action), min_size=count, max_size=count)).map(lambda t: [t[0], *t[1]])


def argvs(command: str) -> st.SearchStrategy:
    """A command line for ``command``: its positionals (sometimes missing), any of its options, sometimes junk."""
    parser = PARSERS[command]
    options = [a for a in parser._actions if a.option_strings and "-h" not in a.option_strings]
    positionals = [a for a in parser._actions if not a.option_strings]
    def mostly(words: st.SearchStrategy) -> st.SearchStrategy:    # present in 9 cases of 10
        return st.tuples(words, st.integers(0, 9)).map(lambda t: t[0] if t[1] else [])

    head = mostly(st.tuples(*[_value(a) for a in positionals]).map(list)) if positionals else st.just([])
    required = [mostly(_option(a)) for a in options if a.required]
    needed = st.tuples(*required).map(lambda xs: [w for x in xs for w in x]) if required else st.just([])
    opts = st.lists(st.sampled_from(options).flatmap(_option), max_size=5).map(lambda xs: [w for x in xs for w in x])
    junk = st.sampled_from([[], [], [], ["--bogus"], ["extra"], ["--help"]])
    return st.tuples(head, needed, opts, junk).map(lambda t: command.split() + t[0] + t[1] + t[2] + t[3])


def _cap(argv: list[str], flag: str, high: int, low: int = 0) -> list[str]:
    """Clamp an integer option into [low, high] (keeping non-numbers, which must fail parsing)."""
    out = list(argv)
    for i, word in enumerate(out[:-1]):
        if word == flag:
            try:
                value = int(out[i + 1])
            except ValueError:
                continue
            if value > high or (value >= 0 and value < low):
                out[i + 1] = str(high if value > high else low)
    return out


#: A chat-completions server for ``describe`` and ``generate --describe`` (set by :func:`_describer_server`).
DESCRIBER_URL = ["http://127.0.0.1:1/v1"]


@pytest.fixture(scope="module", autouse=True)
def _describer_server():
    """Every describer case asks this server (never the local model): it answers a generic description."""
    answer = json.dumps({"choices": [{"message": {"content": "An object of the house."}}]}).encode()
    with serve(lambda body: (200, answer)) as server:
        DESCRIBER_URL[0] = server.url
        yield


def budget(argv: list[str]) -> list[str]:
    """Keep every case cheap: small step budgets, the hashing encoder, few seeds and tasks,
    describers that ask the module's server."""
    command = argv[0]
    server = ["--describer", "openai", "--endpoint", DESCRIBER_URL[0], "--retries", "0", "--timeout", "10"]
    if command == "describe":
        argv = argv + server + ["--model", "fuzz"]
    if command == "generate" and "--describe" in argv:
        argv = argv + server + ["--llm", "fuzz"]
    if command == "train":
        if "--steps" not in argv:
            argv = argv + ["--steps", "1500"]
        argv = _cap(argv, "--steps", 3000)
        argv = _cap(argv, "--eval-interval", 10**6, low=500)
        argv = _cap(argv, "--aux-from-generate", 3)
        argv = _cap(argv, "--aux-random", 3)
        argv = _cap(argv, "--checkpoint-every", 10**6, low=500)
        if "--eval-episodes" not in argv:
            argv = argv + ["--eval-episodes", "1"]      # a stochastic env would evaluate 10 rollouts a point
        argv = _cap(argv, "--eval-episodes", 3)
        if "--explore-steps" not in argv:
            argv = argv + ["--explore-steps", "300"]       # an env without a catalogue is explored for its objects
        argv = _cap(argv, "--explore-steps", 1000)
        argv = [w for w in argv if w != "minilm"] + ["--encoder", "hashing"]
        for flag, high in (("--num-envs", 4), ("--buffer-size", 10**5), ("--batch-size", 512), ("--gradient-steps", 4)):
            argv = _cap(argv, flag, high)                # the deep learner's sizes: memory and time
    if command in ("generate", "clusters"):
        argv = [w for w in argv if w != "minilm"] + ["--encoder", "hashing"]
        argv = _cap(argv, "--n", 6)
        argv = _cap(argv, "--seeds", 3)
        argv = _cap(argv, "--k", 50)
        if "--explore-steps" not in argv:
            argv = argv + ["--explore-steps", "300"]       # the experience and hybrid contexts explore the house
        argv = _cap(argv, "--explore-steps", 1000)
    return argv


def check_outcome(argv: list[str], code: int, out: str, err: str) -> None:
    """The contract of the command line."""
    assert "Traceback" not in err, err
    # progress bars (tqdm's frames "train: 40%|###| 2/5 [00:01<00:01, ...]", written with carriage returns)
    lines = [line for line in err.splitlines() if line.strip() and not re.search(r"\[\d+:\d+", line)]
    name = "ltlaux " + argv[0]
    for line in lines:
        assert line.startswith("ltlaux"), (argv, err)
    allowed = (0, 1, 2) if argv[0] == "check" else (0, 2)
    assert code in allowed, (argv, code, err)
    errors = [line for line in lines if ": error: " in line]
    if code == 2:
        assert len(errors) == 1 and errors[0].startswith(("ltlaux: error:", f"{name}: error:", f"{name} ")), (argv, err)
        FOUND[errors[0].split(": error: ")[1].split(",")[0][:60]] += 1
    else:
        assert not errors, (argv, err)
        if "--json" in argv and "--help" not in argv and out.strip():
            json.loads(out, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c} in {argv}"))


def run_case(argv: list[str]) -> None:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(argv)
        except _StopAfterChecks:
            code = 0
    CASES[" ".join(argv[:2]) if argv[0] == "experiment" else argv[0]] += 1
    CODES[code] += 1
    check_outcome(argv, code, out.getvalue(), err.getvalue())


@pytest.fixture(autouse=True)
def _cheap_experiments(monkeypatch):
    import ltlaux.experiments.paper as paper
    import ltlaux.experiments.sensitivity as sensitivity
    import ltlaux.experiments.worlds as worlds

    def stop(*args, **kwargs):
        raise _StopAfterChecks

    monkeypatch.setattr(paper, "run_paper", stop)
    monkeypatch.setattr(sensitivity, "run_sensitivity", stop)
    monkeypatch.setattr(worlds, "run_worlds", stop)


def _fuzz(command: str, examples: int):
    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                     HealthCheck.filter_too_much])
    @given(argv=argvs(command))
    def test(argv):
        run_case(budget(argv))

    return test


#: cases per command: the cheap ones get many, train and the embedding commands fewer.
EXAMPLES = {"check": 900, "compile": 700, "house": 250, "generate": 300, "clusters": 100, "train": 250,
            "describe": 150,
            "experiment paper": 400, "experiment sensitivity": 200, "experiment worlds": 150, "demo": 300}

#: ``LTLAUX_FUZZ_SCALE=5`` runs five times as many cases (a longer hunt than make test's).
SCALE = float(os.environ.get("LTLAUX_FUZZ_SCALE", "1"))
EXAMPLES = {k: max(1, int(v * SCALE)) for k, v in EXAMPLES.items()}

test_fuzz_check = _fuzz("check", EXAMPLES["check"])
test_fuzz_compile = _fuzz("compile", EXAMPLES["compile"])
test_fuzz_house = _fuzz("house", EXAMPLES["house"])
test_fuzz_generate = _fuzz("generate", EXAMPLES["generate"])
test_fuzz_describe = _fuzz("describe", EXAMPLES["describe"])
test_fuzz_clusters = _fuzz("clusters", EXAMPLES["clusters"])
test_fuzz_train = _fuzz("train", EXAMPLES["train"])
test_fuzz_experiment = _fuzz("experiment paper", EXAMPLES["experiment paper"])
test_fuzz_demo = _fuzz("demo", EXAMPLES["demo"])
test_fuzz_sensitivity = _fuzz("experiment sensitivity", EXAMPLES["experiment sensitivity"])
test_fuzz_worlds = _fuzz("experiment worlds", EXAMPLES["experiment worlds"])


def test_every_command_is_fuzzed():
    assert set(EXAMPLES) == set(PARSERS)


def test_zz_report_the_cases(capsys):
    """Print how many cases ran and the most frequent error kinds (visible with -s or -rP)."""
    with capsys.disabled():
        print(f"\nCLI fuzz: {sum(CASES.values())} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(CASES.items())))
        print("exit codes: " + ", ".join(f"{k}: {v}" for k, v in sorted(CODES.items())))
        print("most frequent errors: " + "; ".join(f"{k} ({v})" for k, v in FOUND.most_common(8)))
    shutil.rmtree(ROOT, ignore_errors=True)
