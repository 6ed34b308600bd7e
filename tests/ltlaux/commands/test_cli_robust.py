"""Issue 12: nothing lost, nothing silent. One test per item, each pinning its message.

Every JSON output here is read with :func:`strict_loads`, which rejects ``NaN`` and
``Infinity`` as JavaScript's ``JSON.parse`` and ``jq`` do.
"""

from __future__ import annotations

import importlib
import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ltlaux.cli import EXIT_BROKEN_PIPE, main

ROOT = Path(__file__).resolve().parents[3]


def _reject(constant: str) -> None:
    raise ValueError(f"non-standard JSON constant {constant}")


def strict_loads(text: str):
    """json.loads that refuses NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_reject)


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def error_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_strict_loads_rejects_what_python_writes():
    with pytest.raises(ValueError, match="NaN"):
        strict_loads(json.dumps(float("nan")))


# ---- 1-5: work and data are not lost -------------------------------------------------------


def test_1_checkpoint_path_is_checked_before_training(capsys, monkeypatch, tmp_path):
    train_module = importlib.import_module("ltlaux.learning.train")

    monkeypatch.setattr(train_module.Trainer, "create", lambda *a, **k: pytest.fail("trained before the check"))
    code, _, err = run(capsys, "train", "F fridge", "--steps", "3000000", "--checkpoint", str(tmp_path / "nodir/x.ckpt"))
    assert code == 2
    assert error_line(err) == (f"ltlaux train: error: expected --checkpoint in an existing directory, got "
                               f"'{tmp_path}/nodir/x.ckpt' (no directory '{tmp_path}/nodir')")
    code, _, err = run(capsys, "train", "F fridge", "--checkpoint", str(tmp_path))
    assert code == 2 and error_line(err) == f"ltlaux train: error: expected --checkpoint a file, got '{tmp_path}' (a directory)"


def test_2_out_is_checked_before_any_seed_runs(capsys, monkeypatch, tmp_path):
    import ltlaux.experiments.paper as paper

    monkeypatch.setattr(paper, "run_paper", lambda *a, **k: pytest.fail("ran before the check"))
    afile = tmp_path / "afile"
    afile.write_text("x")
    code, _, err = run(capsys, "experiment", "paper", "--fast", "--out", str(afile))
    assert code == 2
    assert error_line(err) == f"ltlaux experiment: error: expected --out a directory, got '{afile}' (an existing file)"
    code, _, err = run(capsys, "demo", "--out", str(afile / "sub"))
    assert code == 2 and error_line(err) == (
        f"ltlaux demo: error: expected --out a directory, got '{afile}/sub' ('{afile}' is a file)")


def test_3_resume_with_checkpoint_writes_the_new_path(capsys, tmp_path):
    e, e2 = tmp_path / "e.ckpt", tmp_path / "e2.ckpt"
    assert main(["train", "F fridge", "--steps", "2000", "--no-progress", "--checkpoint", str(e)]) == 0
    before = e.read_bytes()
    capsys.readouterr()
    code, out, _ = run(capsys, "train", "--resume", str(e), "--checkpoint", str(e2), "--steps", "4000", "--json")
    assert code == 0 and strict_loads(out)["steps"] == 4000
    assert e.read_bytes() == before                                  # the resumed file is left as it was
    from ltlaux.learning.trainer import Trainer
    import homegrid

    assert Trainer.load(homegrid.make(), e2).step == 4000


def test_4_resume_refuses_changed_flags_by_name(capsys, tmp_path):
    d = tmp_path / "d.ckpt"
    assert main(["train", "F fridge", "--steps", "2000", "--no-progress", "--checkpoint", str(d)]) == 0
    capsys.readouterr()
    code, _, err = run(capsys, "train", "--resume", str(d), "--alpha", "0.9", "--gamma", "0.5",
                       "--behaviour", "random", "--seed", "7")
    assert code == 2
    assert error_line(err) == (
        "ltlaux train: error: expected --resume to continue the saved run unchanged, got --seed 7 (saved 0), "
        "--alpha 0.9 (saved 0.1), --gamma 0.5 (saved 0.99), --behaviour random (saved epsilon-greedy) "
        "(start a new run to change them)")
    # the saved values themselves are accepted
    code, out, _ = run(capsys, "train", "--resume", str(d), "--alpha", "0.1", "--seed", "0", "--steps", "3000",
                       "--behaviour", "epsilon-greedy", "--json")
    assert code == 0 and strict_loads(out)["steps"] == 3000


def test_5_ctrl_c_saves_a_final_checkpoint_and_says_how_many_steps(capsys, monkeypatch, tmp_path):
    """A real SIGINT in the middle of training: the checkpoint holds what was done, and resumes bit-identically."""
    import homegrid
    kernel_module = importlib.import_module("ltlaux.learning.tabular.kernel")
    from ltlaux.learning.trainer import Trainer

    path, ref = tmp_path / "x.ckpt", tmp_path / "ref.ckpt"
    real = kernel_module.run_steps
    calls = []

    def interrupting(*args):
        real(*args)
        calls.append(1)
        if len(calls) == 3:
            signal.raise_signal(signal.SIGINT)      # the handler only sets a flag

    monkeypatch.setattr(kernel_module, "run_steps", interrupting)
    code, _, err = run(capsys, "train", "F(fridge & F stove)", "--steps", "1000000", "--eval-interval", "50000",
                       "--checkpoint", str(path), "--no-progress")
    assert code == 130
    saved = Trainer.load(homegrid.make(), path).step
    assert 0 < saved < 1_000_000
    assert error_line(err) == (
        f"ltlaux train: interrupted at step {saved} of 1000000; saved a checkpoint holding {saved} steps to "
        f"{path} (continue with: ltlaux train --resume {path})")
    monkeypatch.setattr(kernel_module, "run_steps", real)
    assert main(["train", "--resume", str(path), "--no-progress"]) == 0
    assert main(["train", "F(fridge & F stove)", "--steps", "1000000", "--eval-interval", "50000",
                 "--checkpoint", str(ref), "--no-progress"]) == 0
    env = homegrid.make()
    a, b = Trainer.load(env, path), Trainer.load(env, ref)
    assert a.step == b.step == 1_000_000
    assert np.array_equal(a.bank.q_cells, b.bank.q_cells) and a.curve_steps == b.curve_steps


def test_5_ctrl_c_without_checkpoint_says_nothing_was_saved(capsys, monkeypatch):
    kernel_module = importlib.import_module("ltlaux.learning.tabular.kernel")

    real = kernel_module.run_steps

    def interrupting(*args):
        real(*args)
        signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(kernel_module, "run_steps", interrupting)
    code, _, err = run(capsys, "train", "F fridge", "--steps", "500000", "--no-progress")
    assert code == 130
    assert error_line(err) == "ltlaux train: interrupted at step 5000 of 500000; nothing saved (no --checkpoint)"


# ---- 6-11: no wrong answer without a word ------------------------------------------------------


@pytest.mark.parametrize("command", [["compile", "F Fridge"], ["check", "F Fridge", "--trace", "fridge"]])
def test_6_a_capitalised_proposition_is_rejected_by_name(capsys, command):
    code, _, err = run(capsys, *command)
    assert code == 2
    assert error_line(err) == (
        f"ltlaux {command[0]}: error: expected a lowercase proposition, or an operator and a space before a name, "
        "got 'Fridge' at position 2 (Spot reads it as 'F ridge': write 'fridge' for a proposition, or 'F ridge' "
        "for the operator)")
    assert main(["compile", "GFa"]) == 0 and main(["compile", "F ridge"]) == 0   # the spaced and one-letter forms


def test_7_trace_names_are_checked(capsys):
    code, _, err = run(capsys, "check", "F(fridge & F stove)", "--trace", "fridge;stov")
    assert code == 2
    assert error_line(err) == (
        "ltlaux check: error: expected the formula's propositions (fridge, stove) or objects of the built-in house "
        "in the trace, got 'stov' in letter 1 at position 7")
    code, _, err = run(capsys, "check", "F a", "--trace", "ä")
    assert code == 2
    assert error_line(err) == (
        "ltlaux check: error: expected lowercase proposition names separated by ',' in letter 0, got 'ä' at position 0")
    code, _, err = run(capsys, "check", "F ü", "--trace", "a")
    assert code == 2 and "'ü' at position 2" in error_line(err)


def test_8_an_unsatisfiable_target_is_refused_before_training(capsys, monkeypatch):
    kernel_module = importlib.import_module("ltlaux.learning.tabular.kernel")

    monkeypatch.setattr(kernel_module, "run_steps", lambda *a: pytest.fail("trained an unsatisfiable task"))
    code, _, err = run(capsys, "train", "F(fridge & stove)", "--steps", "3000000")
    assert code == 2
    assert error_line(err) == (
        "ltlaux train: error: expected a target task that some walk through the house satisfies, got "
        "F(fridge & stove) (no accepting state of its DFA is reachable over the house's letters: check that the "
        "objects it needs together share a cell)")


def test_10_max_states_applies_to_the_dfa(capsys):
    code, out, _ = run(capsys, "compile", "F(a & F b)", "--max-states", "4", "--json")
    assert code == 0 and strict_loads(out)["num_states"] == 3
    assert run(capsys, "compile", "F(a & F b)", "--max-states", "3")[0] == 0
    code, _, err = run(capsys, "compile", "F(a & F b)", "--max-states", "2")
    assert code == 2
    assert error_line(err) == "ltlaux compile: error: expected at most max_states=2 automaton states, got 3 at the minimal DFA"


def test_11_timeout_is_honoured_during_spot_and_the_residuals(capsys):
    conjuncts = " & ".join(f"F p{i}" for i in range(12))
    code, _, err = run(capsys, "compile", conjuncts, "--timeout", "1", "--no-progress")
    assert code == 2
    assert error_line(err).startswith("ltlaux compile: error: expected the automaton construction to finish within "
                                      "timeout=1 s, got ")
    import automata
    from ltlaux.commands._io import _Status
    from ltlaux.commands.compile import _residuals

    with pytest.raises(automata.AutomatonLimitError,
                       match=r"^expected compile to finish within --timeout 5 s, got .* at the residual of state 0 of 3$"):
        _residuals(automata.compile_dfa("F(a & F b)"), start=-1e9, timeout=5.0, status=_Status())


def test_11_every_loop_of_the_construction_checks_the_deadline(monkeypatch):
    """The subset construction's edge loop and the minimisation check the clock (not only between phases)."""
    import automata
    from automata import construct

    phases = []
    real = construct.check_time
    monkeypatch.setattr(construct, "check_time", lambda s, t, phase: phases.append(phase) or real(s, t, phase))
    automata.clear_cache()
    automata.compile_dfa("F(a & F b) | F(b & F a) | X[!] X[!] c")
    assert {"Spot translation", "the minimisation"} <= set(phases)
    automata.clear_cache()


# ---- 12-15: a line where a traceback was ------------------------------------------------------------


class _ClosedPipe(io.StringIO):
    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")


@pytest.mark.parametrize("argv", [["compile", "F(a & F b)", "--json"], ["house"], ["clusters", "--encoder", "hashing",
                                  "--no-cache"], ["generate", "F fridge", "--n", "2", "--encoder", "hashing", "--no-cache"]])
def test_12_a_closed_pipe_ends_quietly(argv, monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", _ClosedPipe())
    assert main(argv) == EXIT_BROKEN_PIPE
    assert capsys.readouterr().err == ""


def test_12_a_real_closed_pipe_exits_141_without_a_word(tmp_path):
    food = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "ltlaux.cli", "compile", food, "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env, cwd=tmp_path)
    proc.stdout.close()                       # the reader is gone before the first write
    err = proc.stderr.read().decode()
    assert proc.wait() == EXIT_BROKEN_PIPE and err == ""


def test_13_png_and_plot_paths_are_checked(capsys, tmp_path):
    cases = [
        (["house", "--png", f"{tmp_path}/nodir/x.png"],
         f"ltlaux house: error: expected --png in an existing directory, got '{tmp_path}/nodir/x.png' "
         f"(no directory '{tmp_path}/nodir')"),
        (["house", "--png", f"{tmp_path}/x.txt"],
         f"ltlaux house: error: expected --png a file name ending in .png, got '{tmp_path}/x.txt'"),
        (["house", "--png", str(tmp_path)],
         f"ltlaux house: error: expected --png a file name ending in .png, got '{tmp_path}'"),
        (["clusters", "--encoder", "hashing", "--no-cache", "--plot", f"{tmp_path}/c.xyz"],
         f"ltlaux clusters: error: expected --plot a file name ending in .png, .pdf or .svg, got '{tmp_path}/c.xyz'"),
    ]
    for argv, message in cases:
        code, _, err = run(capsys, *argv)
        assert code == 2 and error_line(err) == message
    os.mkdir(tmp_path / "d.png")
    code, _, err = run(capsys, "house", "--png", str(tmp_path / "d.png"))
    assert code == 2 and error_line(err) == f"ltlaux house: error: expected --png a file, got '{tmp_path}/d.png' (a directory)"
    assert not (tmp_path / "d.png.png").exists()


def test_14_jobs_and_dask_are_checked_first(capsys, monkeypatch, tmp_path):
    import ltlaux.experiments.paper as paper

    monkeypatch.setattr(paper, "run_paper", lambda *a, **k: pytest.fail("ran before the check"))
    code, _, err = run(capsys, "experiment", "paper", "--fast", "--jobs", "0", "--out", str(tmp_path))
    assert code == 2 and error_line(err) == "ltlaux experiment: error: expected --jobs an integer >= 1, got 0"
    code, _, err = run(capsys, "experiment", "paper", "--fast", "--dask", "tcp://127.0.0.1:1", "--out", str(tmp_path))
    assert code == 2
    assert error_line(err) == ("ltlaux experiment: error: expected a reachable Dask scheduler at --dask "
                               "tcp://127.0.0.1:1, got Connection refused")
    code, _, err = run(capsys, "experiment", "paper", "--dask", "nonsense", "--out", str(tmp_path))
    assert code == 2 and error_line(err) == (
        "ltlaux experiment: error: expected --dask a scheduler address such as tcp://127.0.0.1:8786, got 'nonsense'")


def test_15_warnings_are_one_line(capsys):
    code, _, err = run(capsys, "train", "F fridge & G !stove", "--steps", "2000", "--no-progress")
    assert code == 0
    assert err.splitlines() == [
        "ltlaux train: warning: target task F fridge & G!stove can be falsified after it is first satisfied (an "
        "accepting state that is not a sink: a weak X or a G obligation); the learner ends the task at its first "
        "acceptance, so it learns only to reach that point (use X[!] for a required next step)",
        "ltlaux train: warning: no training episode satisfied the target in 2,000 steps (2 episodes), so its reward "
        "was never seen and nothing was learned for it; try more steps (--steps) or an optimistic q_init (e.g. "
        "--q-init 0.001)"]


def test_15_cache_dir_is_checked_before_work(capsys):
    code, _, err = run(capsys, "generate", "F fridge", "--n", "2", "--cache-dir", "/proc/nope")
    assert code == 2
    assert error_line(err) == ("ltlaux generate: error: expected --cache-dir a directory that can be created, got "
                               "'/proc/nope' (No such file or directory)")


def test_argparse_errors_are_one_line(capsys):
    code, _, err = run(capsys, "train", "F fridge", "--steps", "many")
    assert code == 2
    assert error_line(err) == ("ltlaux train: error: argument --steps: expected an integer >= 0, got 'many' "
                               "(see ltlaux train --help)")
    code, _, err = run(capsys, "train", "F fridge", "--horizon", str(2**63))      # found by the CLI fuzz test
    assert code == 2
    assert error_line(err) == ("ltlaux train: error: argument --horizon: expected an integer >= 1 and < 2**62, got "
                               "'9223372036854775808' (see ltlaux train --help)")
    code, _, err = run(capsys, "clusters", "--seed", "-1", "--encoder", "hashing")  # found by the CLI fuzz test
    assert code == 2 and error_line(err) == ("ltlaux clusters: error: argument --seed: expected an integer >= 0, "
                                             "got '-1' (see ltlaux clusters --help)")


# ---- 16-18: output that other tools can read ----------------------------------------------------------


def test_16_experiment_outputs_are_strict_json(capsys, tmp_path):
    out = tmp_path / "o"
    code, stdout, _ = run(capsys, "experiment", "paper", "--seeds", "1", "--steps", "2000", "--eval-interval", "1000",
                          "--conditions", "single", "--serial", "--no-progress", "--out", str(out), "--json")
    assert code == 0
    payload = strict_loads(stdout)
    for name in ("results.json", "runs.json"):
        strict_loads((out / name).read_text())
    assert payload["files"]["results"] == str(out / "results.json")


def test_16_strict_json_writer_turns_non_finite_values_into_null():
    from ltlaux import jsonio

    text = jsonio.dumps({"a": [np.nan, np.inf, -np.inf, np.float32(1.5)], "b": (1, 2), "c": np.int64(3)})
    assert strict_loads(text) == {"a": [None, None, None, 1.5], "b": [1, 2], "c": 3}


@pytest.mark.parametrize("argv", [
    ["compile", "F(a & X b)", "--json"], ["check", "a U b", "--trace", "a;b", "--json"], ["house", "--json"],
    ["train", "F fridge", "--steps", "1000", "--json"],
    ["generate", "F(fridge & F stove)", "--n", "2", "--encoder", "hashing", "--no-cache", "--json"],
    ["generate", "F fridge", "--n", "2", "--method", "random-sequential", "--json"],
    ["clusters", "--encoder", "hashing", "--no-cache", "--json"],
])
def test_16_every_json_on_stdout_is_strict(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 0 and all(line.startswith(f"ltlaux {argv[0]}: warning: ") for line in err.splitlines())
    strict_loads(out)


def test_17_hoa_and_dot_say_finite_words(capsys):
    import spot

    code, hoa, _ = run(capsys, "compile", "F(a & F b)", "--hoa")
    assert code == 0 and hoa.endswith("--END--\n")
    assert "Buchi" not in hoa and 'name: "DFA over finite words: F(a & F b)"' in hoa
    assert spot.automaton(hoa).num_states() == 3
    code, dot, _ = run(capsys, "compile", "F(a & F b)", "--dot")
    assert code == 0 and "finite words" in dot and "chi" not in dot and dot.endswith("}\n")


def test_18_json_and_no_progress_silence_the_model_loaders(capsys, monkeypatch):
    import ltlaux.commands._io as io_module

    calls = []
    monkeypatch.setattr(io_module, "quiet_libraries", lambda: calls.append(1))
    for env in ("HF_HUB_DISABLE_PROGRESS_BARS", "TRANSFORMERS_VERBOSITY"):
        monkeypatch.delenv(env, raising=False)
    assert main(["generate", "F fridge", "--n", "1", "--encoder", "hashing", "--no-cache", "--json"]) == 0
    assert main(["clusters", "--encoder", "hashing", "--no-cache", "--no-progress"]) == 0
    assert main(["clusters", "--encoder", "hashing", "--no-cache"]) == 0      # progress on: not silenced
    assert calls == [1, 1]
    monkeypatch.undo()
    io_module.quiet_libraries()
    assert os.environ["HF_HUB_DISABLE_PROGRESS_BARS"] == "1" and os.environ["TRANSFORMERS_VERBOSITY"] == "error"


@pytest.mark.slow
def test_18_loading_minilm_with_json_writes_nothing_on_stderr(capsys, tmp_path):
    code, out, err = run(capsys, "generate", "F fridge", "--n", "1", "--cache-dir", str(tmp_path), "--json")
    assert code == 0 and err == ""
    strict_loads(out)


# ---- 19-21 ------------------------------------------------------------------------------------------


@pytest.fixture
def flat(tmp_path):
    """A small map and its objects (copied from the built-in house's format)."""
    import homegrid

    text = "#######\n#..a..#\n#.@..b#\n#######\n"
    toml = ('[[object]]\nname = "apple"\nletter = "a"\nzone = "kitchen"\ndescription = "A red apple."\n'
            '[[object]]\nname = "bed"\nletter = "b"\nzone = "bedroom"\ndescription = "A soft bed."\n')
    (tmp_path / "flat.txt").write_text(text)
    (tmp_path / "flat.toml").write_text(toml)
    homegrid.make(str(tmp_path / "flat.txt"), str(tmp_path / "flat.toml"))   # the fixture itself is valid
    return tmp_path / "flat.txt", tmp_path / "flat.toml"


def test_19_map_needs_objects_and_generate_clusters_accept_map(capsys, flat):
    m, o = map(str, flat)
    for argv in (["house", "--map", m], ["train", "F apple", "--map", m],
                 ["experiment", "paper", "--map", m, "--task", "F apple"]):
        code, _, err = run(capsys, *argv)
        assert code == 2
        assert error_line(err) == (f"ltlaux {argv[0]}: error: expected --objects with --map (a map's letters are "
                                   f"defined by its objects file), got --map '{m}' alone")
    for argv in (["generate", "F apple", "--context", "experience", "--map", m],
                 ["clusters", "--context", "experience", "--map", m]):
        code, _, err = run(capsys, *argv, "--encoder", "hashing", "--no-cache")
        assert code == 2
        assert error_line(err) == (f"ltlaux {argv[0]}: error: expected --objects with --map (a map's letters are "
                                   "defined by its objects file), got --map alone")
    code, out, _ = run(capsys, "generate", "F(apple & F bed)", "--objects", o, "--n", "1", "--method", "random-swap",
                       "--json")
    assert code == 0 and strict_loads(out)["tasks"][0]["formula"] == "F(bed & F apple)"
    code, _, err = run(capsys, "clusters", "--context", "experience", "--map", m, "--objects", o, "--explore-steps",
                       "500", "--encoder", "hashing", "--no-cache", "--k", "2")
    assert code == 0, err
    code, _, err = run(capsys, "experiment", "paper", "--map", m, "--objects", o)
    assert code == 2
    assert error_line(err) == ("ltlaux experiment: error: expected --task FORMULA with --map (the default task names "
                               f"the built-in house's objects), got none for --map '{m}'")


def test_20_catalogue_is_a_mapping_too():
    import homegrid

    cat = homegrid.make().unwrapped.catalogue
    assert cat.keys() == cat.names and [o.name for o in cat.values()] == list(cat.names)
    assert dict(cat.items())["fridge"] is cat["fridge"] and cat.get("nope") is None


def test_20_swap_counts_cover_every_slot(capsys):
    for method in ("ucb", "random-swap"):
        code, out, _ = run(capsys, "generate", "F(kitchen_cabinet & F(cooking_pot & F stove))", "--n", "20",
                           "--method", method, "--encoder", "hashing", "--no-cache", "--json")
        assert code == 0 and strict_loads(out)["same_zone"]["total"] == 60     # 20 tasks x 3 slots, both methods


def test_20_generate_with_a_dict_catalogue_is_a_config_error():
    from ltlaux.generation.embeddings import HashingEncoder
    from ltlaux.errors import ConfigError
    from ltlaux.generation.generate import generate_auxiliary_tasks

    with pytest.raises(ConfigError, match=r"^expected a catalogue \(a sequence of objects with name, zone and "
                                          r"description, such as env.unwrapped.catalogue\), got dict$"):
        generate_auxiliary_tasks("F fridge", {"fridge": "cold"}, n=1, encoder=HashingEncoder())


def test_20_numba_cache_dir_is_documented():
    assert "NUMBA_CACHE_DIR" in (ROOT / "README.md").read_text()


def test_21_long_work_shows_a_status_line_unless_quiet(capsys):
    import time

    from ltlaux.commands._io import working

    with working("ltlaux compile", True, delay=0.0) as status:
        status.text = "translating"
        time.sleep(1.2)
    err = capsys.readouterr().err
    assert "ltlaux compile: translating (" in err and err.endswith("ltlaux compile: done after 1 s\x1b[K\n")
    with working("ltlaux compile", False, delay=0.0):
        time.sleep(0.2)
    assert capsys.readouterr().err == ""
    with pytest.raises(KeyError), working("ltlaux compile", True, delay=0.0):
        time.sleep(0.3)
        raise KeyError
    assert capsys.readouterr().err.endswith("\r\x1b[K")        # erased: the error line will stand alone


def test_21_compile_and_house_take_no_progress_and_json_quiets_them(capsys):
    import argparse

    from ltlaux.commands._io import progress_enabled

    assert main(["compile", "F a", "--no-progress"]) == 0 and main(["house", "--no-progress"]) == 0
    assert not progress_enabled(argparse.Namespace(format="json"))
    assert not progress_enabled(argparse.Namespace(json=True)) and progress_enabled(argparse.Namespace())


# ---- the doc mismatches ---------------------------------------------------------------------------


def test_docs_train_prints_tasks_as_the_docs_write_them(capsys):
    code, out, _ = run(capsys, "train", "F(fridge & F stove)", "--steps", "1000", "--no-progress")
    assert code == 0 and "  target: F(fridge & F stove)" in out.splitlines()


def test_docs_help_texts(capsys):
    with pytest.raises(SystemExit):
        from ltlaux.cli import build_parser

        build_parser().parse_args(["demo", "--help"])
    demo = capsys.readouterr().out
    assert "--fast" not in demo
    assert main(["train", "--help"]) == 0
    train_help = capsys.readouterr().out
    assert "``" not in train_help and "::" not in train_help


@pytest.mark.slow
def test_docs_readme_experiment_on_your_own_house_runs(capsys, tmp_path):
    """The README's own-house command (it needs --n-aux 3: two objects of three admit only 3 swaps), on a tiny budget."""
    import re
    import shlex

    readme = (ROOT / "README.md").read_text()
    line = next(x for x in readme.splitlines() if x.startswith("$ ltlaux experiment paper --map flat.txt"))
    doc = (ROOT / "docs" / "homegrid.md").read_text()
    text, toml = re.findall(r"```(?:text|toml)\n(.*?)```", doc[doc.index("### Your own map"):], re.S)[:2]
    (tmp_path / "flat.txt").write_text(text)
    (tmp_path / "flat.toml").write_text(toml)
    argv = [a.replace("flat.", f"{tmp_path}/flat.") for a in shlex.split(line)[2:]]
    code, out, err = run(capsys, *argv, "--seeds", "1", "--steps", "2000", "--eval-interval", "1000", "--serial",
                         "--no-progress", "--out", str(tmp_path / "o"), "--json")
    assert code == 0, err
    strict_loads(out)
    strict_loads((tmp_path / "o" / "results.json").read_text())


def test_fuzz_finding_a_binary_objects_file_is_one_line(capsys, tmp_path):
    png = tmp_path / "x.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n")
    code, _, err = run(capsys, "clusters", "--objects", str(png), "--encoder", "hashing", "--no-cache")
    assert code == 2
    assert error_line(err) == f"ltlaux clusters: error: expected a UTF-8 objects file, got undecodable bytes in '{png}'"
