"""The config tree and its one validator: curgen/checks.py's messages, every config's checks, and `override`,
which sets any field by its dotted path from text (what `replicate.py --set` does)."""

from __future__ import annotations

import json
from dataclasses import asdict, fields, is_dataclass

import numpy as np
import pytest

from curgen import checks
from curgen.config import (
    QUICK,
    SET_ELSEWHERE,
    BanditConfig,
    CMDPConfig,
    DQNMCConfig,
    DQNNetworkConfig,
    FactoredConfig,
    RetrievalConfig,
    RunConfig,
    SearchConfig,
    StudentConfig,
    TeacherConfig,
    ThompsonConfig,
    TSCLConfig,
    override,
)

# --------------------------------------------------------------------------------------------------------
# The validator


@pytest.mark.parametrize(("call", "message"), [
    (lambda: checks.check_int("n", 0, 1), "n = 0 is not allowed: it must be a positive integer"),
    (lambda: checks.check_int("n", -1, 0), "n = -1 is not allowed: it must be a non-negative integer"),
    (lambda: checks.check_int("n", 2, 3), "n = 2 is not allowed: it must be an integer >= 3"),
    (lambda: checks.check_int("n", 7, 1, 5, " (five at most)"),
     "n = 7 is not allowed: it must be an integer in 1..5 (five at most)"),
    (lambda: checks.check_int("n", True, 0), "n = True is not allowed: it must be a non-negative integer"),
    (lambda: checks.check_int("n", 2.0, 1), "n = 2.0 is not allowed: it must be a positive integer"),
    (lambda: checks.check_number("x", 0.0, 0.0, low_open=True), "x = 0.0 is not allowed: it must be a positive number"),
    (lambda: checks.check_number("x", -1, 0.0), "x = -1 is not allowed: it must be a number >= 0"),
    (lambda: checks.check_number("x", 3, high=2.5, high_open=True), "x = 3 is not allowed: it must be a number < 2.5"),
    (lambda: checks.check_number("x", float("nan")), "x = nan is not allowed: it must be a finite number"),
    (lambda: checks.check_number("x", float("inf"), 0.0), "x = inf is not allowed: it must be a number >= 0"),
    (lambda: checks.check_number("x", "1"), "x = '1' is not allowed: it must be a finite number"),
    (lambda: checks.check_number("x", 0.0, 0.0, 1.0, low_open=True), r"x = 0.0 is not allowed: it must lie in (0, 1]"),
    (lambda: checks.check_unit_interval("p", 1.5), "p = 1.5 is not allowed: it must lie in [0, 1]"),
    (lambda: checks.check_unit_interval("p", False), "p = False is not allowed: it must lie in [0, 1]"),
    (lambda: checks.check_bool("b", 1), "b = 1 is not allowed: it must be True or False"),
    (lambda: checks.check_str("s", ""), "s = '' is not allowed: it must be a non-empty string"),
    (lambda: checks.check_choice("c", "c", ("a", "b")), "c = 'c' is not allowed: it must be one of ['a', 'b']"),
    (lambda: checks.check_choice("c", ["a"], {"a": 1}), "c = ['a'] is not allowed: it must be one of ['a']"),
    (lambda: checks.check_seeds("s", (1, 1), 1, 9), "s = (1, 1) is not allowed: it must be a tuple of at least 1 "
                                                    "distinct integers in 0..9"),
    (lambda: checks.check_seeds("s", [1, 2], 1, 9), "s = [1, 2] is not allowed: it must be a tuple of at least 1 "
                                                    "distinct integers in 0..9"),
    (lambda: checks.check_seeds("s", (10,), 1, 9), "s = (10,) is not allowed: it must be a tuple of at least 1 "
                                                   "distinct integers in 0..9"),
    (lambda: checks.check_tuple("t", (1, 2), checks.is_int, "integers", length=3),
     r"t = (1, 2) is not allowed: it must be a tuple of 3 integers"),
    (lambda: checks.check_names("r", ("x",), ("a", "b")),
     r"r = ('x',) is not allowed: it must be a tuple of at least 1 names from ['a', 'b']"),
])
def test_each_check_refuses_in_one_line_naming_the_value_and_what_is_allowed(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert str(error.value) == message


def test_the_checks_pass_what_is_allowed_numpy_scalars_included():
    checks.check_int("n", np.int64(3), 1, 3)
    checks.check_number("x", np.float32(0.5), 0.0, 1.0)
    checks.check_number("x", 1.0, 0.0, 1.0)
    checks.check_unit_interval("p", 0)
    checks.check_bool("b", False)
    checks.check_choice("c", "b", ("a", "b"))
    checks.check_seeds("s", (0, np.uint32(9)), 2, 9)
    checks.check_tuple("t", (), checks.is_int, "integers", at_least=0)
    checks.check_names("r", ("a", "a"), ("a", "b"))


def test_checks_sit_below_every_layer():
    """curgen/checks.py imports nothing of curgen, so the world may use it."""
    import ast
    from pathlib import Path

    tree = ast.parse(Path(checks.__file__).read_text())
    imported = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert imported and not [m for m in imported if m.split(".")[0] == "curgen"]


# --------------------------------------------------------------------------------------------------------
# Every config's checks


CONFIGS = (StudentConfig, TeacherConfig, CMDPConfig, SearchConfig, BanditConfig, TSCLConfig, RetrievalConfig,
           DQNMCConfig, FactoredConfig, RunConfig)


@pytest.mark.parametrize(("cls", "overrides", "message"), [
    (StudentConfig, {"delta": (1, -1, 2)}, "delta = (1, -1, 2) is not allowed: it must be a tuple of 3 "
                                           "non-negative integers (same, adjacent and diagonal rooms)"),
    (StudentConfig, {"alpha": 0.0}, "alpha = 0.0 is not allowed: it must lie in (0, 1]"),
    (TeacherConfig, {"exploration_steps": 0}, "exploration_steps = 0 is not allowed: it must be a positive integer "
                                              "or None (the decay then lasts exploration_fraction x planned steps)"),
    (TeacherConfig, {"mask_forced": "yes"}, "mask_forced = 'yes' is not allowed: it must be True or False"),
    (TeacherConfig, {"learning_starts": -1}, "learning_starts = -1 is not allowed: it must be a non-negative integer"),
    (CMDPConfig, {"reward_scale": 0}, "reward_scale = 0 is not allowed: it must be a positive number"),
    (BanditConfig, {"max_length": 6}, "max_length = 6 is not allowed: it must be an integer in 0..5"),
    (BanditConfig, {"noise_shape": -2.0}, "noise_shape = -2.0 is not allowed: it must be a positive number"),
    (TSCLConfig, {"variant": "windows"},
     "variant = 'windows' is not allowed: it must be one of ['sampling', 'window']"),
    (RetrievalConfig, {"explore_final": 1.5}, "explore_final = 1.5 is not allowed: it must lie in [0, 1]"),
    (DQNMCConfig, {"updates_per_episode": -1},
     "updates_per_episode = -1 is not allowed: it must be a non-negative integer"),
    (RunConfig, {"zero_shot_tasks": 626}, "zero_shot_tasks = 626 is not allowed: it must be an integer in 1..625 "
                                          "(there are 625 test tasks)"),
    (RunConfig, {"readings": ("strict",)}, "readings = ('strict',) is not allowed: it must be a tuple of at least 1 "
                                           "names from ['literal', 'goal-reward']"),
    (RunConfig, {"policy": ""}, "policy = '' is not allowed: it must be a non-empty string (a teacher's name or "
                                "FILE.py:FACTORY)"),
])
def test_a_config_refuses_a_bad_value_in_one_line(cls, overrides, message):
    with pytest.raises(ValueError) as error:
        cls(**overrides)
    assert str(error.value) == message


@pytest.mark.parametrize("cls", CONFIGS)
def test_defaults_are_allowed(cls):
    assert cls() == cls()


def test_the_run_config_holds_every_teachers_settings_at_their_tuned_defaults():
    config = RunConfig()
    assert (config.bandit, config.tscl, config.retrieval, config.dqn_mc) == (BanditConfig(), TSCLConfig(),
                                                                             RetrievalConfig(), DQNMCConfig())
    assert QUICK.bandit == BanditConfig()  # --quick shrinks budgets, never a teacher's settings
    assert (BanditConfig().pessimism, TSCLConfig().window, RetrievalConfig().k, DQNMCConfig().updates_per_episode) \
        == (3.0, 10, 20, 4)
    # The manifest's resolved config is json of asdict(config) (curgen/run/provenance.py): the teachers are in it.
    resolved = json.loads(json.dumps(asdict(config)))
    assert resolved["bandit"]["pessimism"] == 3.0 and resolved["tscl"]["variant"] == "sampling"
    assert resolved["retrieval"]["k"] == 20 and resolved["dqn_mc"]["updates_per_episode"] == 4


def test_the_fields_two_teachers_share_are_declared_once_at_each_ones_values():
    """The paper's DQN and dqn-mc share `DQNNetworkConfig`; the bandit and the factored model `ThompsonConfig`,
    each setting its own longest curriculum and pessimism. Every default is the value each teacher was run with."""
    network = {"hidden": 128, "lr": 5e-4, "buffer_size": 5000, "batch_size": 64, "grad_norm_clipping": 10.0}
    for cls in (TeacherConfig, DQNMCConfig):
        assert issubclass(cls, DQNNetworkConfig) and {k: asdict(cls())[k] for k in network} == network
    shared = {"prior_precision": 1.0, "intercept_precision": 0.01, "exploration_scale": 1.0,
              "exploration_fraction": 0.5, "noise_shape": 2.0, "noise_scale": 1.0}
    for cls, own in ((BanditConfig, {"max_length": 3, "pessimism": 3.0, "source_prior_mean": 0.3, "pairs": True}),
                     (FactoredConfig, {"max_length": 5, "pessimism": 0.0, "presence_precision": 100.0})):
        assert issubclass(cls, ThompsonConfig) and asdict(cls()) == {**shared, **own}
    with pytest.raises(ValueError, match="grad_norm_clipping = 0.0 is not allowed"):
        DQNMCConfig(grad_norm_clipping=0.0)
    with pytest.raises(ValueError, match="noise_scale = 0.0 is not allowed"):
        FactoredConfig(noise_scale=0.0)


# --------------------------------------------------------------------------------------------------------
# override: one field by its dotted path, from text


def _leaves(config, prefix: str = ""):
    """(dotted path, value) of every field of the config tree that is not itself a config."""
    for f in fields(config):
        value = getattr(config, f.name)
        if is_dataclass(value):
            yield from _leaves(value, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", value


def _text(value) -> str:
    """How the command line writes ``value``."""
    if isinstance(value, bool):
        return str(value).lower()
    if value is None:
        return "none"
    if isinstance(value, tuple):
        return ",".join(_text(v) for v in value)
    return repr(value) if isinstance(value, float) else str(value)


@pytest.mark.parametrize("config", [RunConfig(), QUICK], ids=["default", "quick"])
def test_every_leaf_of_the_tree_can_be_set_from_its_own_text(config):
    """Writing each field's current value back as text leaves the config equal: every declared type of the
    tree (int, float, bool, str, tuples, int | None) parses."""
    leaves = dict(_leaves(config))
    assert {"student.alpha", "teacher.exploration_steps", "cmdp.max_sources", "search.stage1_seeds", "bandit.pairs",
            "tscl.variant", "retrieval.k", "dqn_mc.lr", "sensitivity_rewards", "readings", "seeds"} <= set(leaves)
    for path, value in leaves.items():
        if path not in SET_ELSEWHERE:
            assert override(config, path, _text(value)) == config, path


@pytest.mark.parametrize(("path", "text", "expected"), [
    ("seeds", "3", 3),
    ("student.alpha", "0.25", 0.25),
    ("bandit.prior_precision", "2", 2.0),
    ("tscl.variant", "window", "window"),
    ("dqn_mc.updates_per_episode", "8", 8),
    ("teacher.exploration_steps", "3000", 3000),
    ("teacher.exploration_steps", "none", None),
    ("search.stage1_seeds", "4, 5", (4, 5)),
    ("student.delta", "1,2,3", (1, 2, 3)),
    ("readings", "goal-reward", ("goal-reward",)),
    ("sensitivity_teacher_rewards", "", ()),
])
def test_override_parses_by_the_declared_type_and_changes_that_field_alone(path, text, expected):
    config = override(RunConfig(), path, text)
    *groups, name = path.split(".")
    holder, default = config, RunConfig()
    for group in groups:
        holder, default = getattr(holder, group), getattr(default, group)
    assert getattr(holder, name) == expected and type(getattr(holder, name)) is type(expected)
    changed = {p for (p, v), (_, d) in zip(_leaves(config), _leaves(RunConfig()), strict=True) if v != d}
    assert changed <= {path}


def test_overrides_compose_and_keep_the_other_flags():
    config = override(override(QUICK, "bandit.pessimism", "1"), "bandit.pairs", "false")
    assert (config.bandit.pessimism, config.bandit.pairs, config.seeds) == (1.0, False, QUICK.seeds)
    assert config.search == QUICK.search


@pytest.mark.parametrize(("path", "text", "message"), [
    ("nope", "1", "key 'nope' is unknown: the run config has the fields seeds, readings, "),
    ("bandit.prior_scale", "2", "key 'bandit.prior_scale' is unknown: bandit has the fields max_length, "
                                "prior_precision, "),
    ("seeds.x", "1", "key 'seeds.x' is unknown: seeds is a single setting and has no fields"),
    ("bandit", "1", "key 'bandit' is a group of settings, not one: give one of bandit.max_length, "),
    ("bandit.", "1", "key 'bandit.' is unknown: bandit has the fields "),
    ("student.goal_reward", "5", "key 'student.goal_reward' cannot be set: each reading sets it"),
    ("seeds", "two", "seeds = 'two' is not allowed: it must be an integer"),
    ("seeds", "2.5", "seeds = '2.5' is not allowed: it must be an integer"),
    ("seeds", "0", "seeds = 0 is not allowed: it must be a positive integer"),
    ("bandit.pessimism", "-1", "bandit.pessimism = -1.0 is not allowed: it must be a number >= 0"),
    ("bandit.pessimism", "lots", "bandit.pessimism = 'lots' is not allowed: it must be a number"),
    ("bandit.pairs", "yes", "bandit.pairs = 'yes' is not allowed: it must be true or false"),
    ("tscl.variant", "windows", "tscl.variant = 'windows' is not allowed: it must be one of ['sampling', 'window']"),
    ("teacher.exploration_steps", "soon", "teacher.exploration_steps = 'soon' is not allowed: it must be an integer "
                                          "or none"),
    ("student.delta", "1,2", "student.delta = '1,2' is not allowed: it must be 3 comma-separated integers"),
    ("sensitivity_rewards", "0,x", "sensitivity_rewards = '0,x' is not allowed: it must be comma-separated numbers"),
    ("search.stage2_seeds", "0", "search.stage2_seeds = (0,) is not allowed: it must be a tuple of at least 2 "
                                 "distinct integers in 0..4294967295"),
    ("search.stage1_seeds", "1000", "stage2_seeds [1000] are also stage1_seeds"),
])
def test_override_refuses_a_bad_key_or_value_in_one_line(path, text, message):
    with pytest.raises(ValueError) as error:
        override(RunConfig(), path, text)
    assert str(error.value).startswith(message) and "\n" not in str(error.value)
