"""The information protocol of the teachers from the literature (`curgen.teachers.HANDED`, `curgen.teachers.FORMS`).

Every teacher may use the CMDP's observation, info and reward and the layout's static facts; a form states what
else it is handed. Here each blind form runs through the experiments' harness with the square's symmetries and the
world's transition model replaced by objects that fail when used, and completes; each form handed a prior fails
under the patch of that prior alone, so the patches are seen to reach what they replace and a pass is not
vacuous. The patches replace the names where the teachers' modules look them up (module attributes), and a last
test checks that no teacher's module holds a prior under a name of its own, which a patch would not reach."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest

from curgen import cmdp, teachers
from curgen.config import RunConfig
from curgen.studies import experiments as ex
from curgen.teachers import bandit, dqn_mc, factored, frame, retrieval, tscl
from curgen.world import fourrooms, reference, student, symmetry
from curgen.world import gridworld as gw

TINY = RunConfig(seeds=1, interpolation_episodes=6, extrapolation_train_episodes=6, extrapolation_test_episodes=3,
                 zero_shot_tasks=2)
SEED = 100
"""A tuning seed (the reported runs' seeds are never run here)."""
MODULES = (tscl, bandit, retrieval, dqn_mc, factored)
"""The modules of the teachers from the literature."""
BLIND = tuple(labels[0] for labels in teachers.FORMS.values())
WITH_PRIORS = tuple((label, prior) for labels in teachers.FORMS.values() for label in labels[1:]
                    for prior in teachers.HANDED[label])
"""(form, one prior it is handed) for every form handed any."""
MODEL_CARRIERS = ("SUCCESSORS", "_successors", "target_task", "static_source", "dynamic_source")
"""What in `curgen.world.gridworld` carries the transition model: its array, and the functions that build a task's
dynamics from it."""


class PriorUsed(AssertionError):
    """A teacher read a prior that was patched out."""


class Poisoned:
    """Stands in for an array of a prior: indexing, converting, iterating, measuring or reading an attribute of
    it raises PriorUsed."""

    def __init__(self, name: str) -> None:
        self.name = name

    def _fail(self, *args, **kwargs):
        raise PriorUsed(self.name)

    __getitem__ = __array__ = __iter__ = __len__ = __index__ = __int__ = __float__ = _fail

    def __getattr__(self, attribute: str):
        if attribute.startswith("__"):
            raise AttributeError(attribute)
        raise PriorUsed(f"{self.name}.{attribute}")


def poisoned_function(name: str):
    def fail(*args, **kwargs):
        raise PriorUsed(name)

    return fail


def symmetry_carriers() -> list[tuple[types.ModuleType, str]]:
    """(module, name) of every array and function of `curgen.world.symmetry` and `curgen.teachers.frame`: the maps
    of the symmetries, the frames built from them, and what applies them."""
    carriers = []
    for module in (symmetry, frame):
        for name, value in vars(module).items():
            own_function = isinstance(value, types.FunctionType) and value.__module__ == module.__name__
            if not name.startswith("_") and (isinstance(value, np.ndarray) or own_function):
                carriers.append((module, name))
    return carriers


def patch_symmetry(monkeypatch) -> None:
    for module, name in symmetry_carriers():
        label = f"{module.__name__}.{name}"
        array = isinstance(getattr(module, name), np.ndarray)
        monkeypatch.setattr(module, name, Poisoned(label) if array else poisoned_function(label))


def patch_model(monkeypatch) -> None:
    """Each teacher module's `gw` becomes gridworld without the transition model (the CMDP's own stays whole), and
    TSCL's evaluations of the student fail."""
    view = types.SimpleNamespace(**vars(gw))
    for name in MODEL_CARRIERS:
        setattr(view, name, Poisoned(f"gridworld.{name}") if name == "SUCCESSORS" else poisoned_function(name))
    for module in MODULES:
        monkeypatch.setattr(module, "gw", view)
    for name in ("expected_steps", "_expected_steps", "proxy"):
        monkeypatch.setattr(tscl, name, poisoned_function(f"tscl.{name}"))


PATCHES = {"symmetry": patch_symmetry, "model": patch_model}


def run(name: str) -> pd.DataFrame:
    """Extrapolation, then a fresh teacher trained and frozen for zero-shot, through the experiments' harness."""
    return pd.concat([ex.run_extrapolation(TINY, "goal-reward", SEED, name),
                      ex.run_frozen(TINY, "goal-reward", SEED, name)], ignore_index=True)


def test_the_patches_cover_the_symmetries():
    names = {name for _, name in symmetry_carriers()}
    assert {"CELL_MAP", "ROOM_MAP", "ACTION_MAP", "INVERSE_ACTION_MAP", "Q_PERMUTATION", "TASK_MAP", "map_action",
            "between", "TASK_FRAME", "frame_of", "relation_of", "to_world", "to_canonical", "canonical_cells",
            "canonical_q"} <= names
    with pytest.raises(PriorUsed):
        np.asarray(Poisoned("x"))
    with pytest.raises(PriorUsed):
        Poisoned("x")[0, 1]


@pytest.mark.parametrize("name", BLIND)
def test_a_blind_form_runs_without_the_symmetries_or_the_model(name, monkeypatch, one_thread):
    patch_symmetry(monkeypatch)
    patch_model(monkeypatch)
    df = run(name)
    assert len(df) == TINY.extrapolation_train_episodes * 2 + TINY.extrapolation_test_episodes + TINY.zero_shot_tasks
    assert set(df["teacher"]) == {name}
    assert (df["n_sources"] > 0).any()  # it chose sources, so its choosing ran, not only the target


@pytest.mark.parametrize(("name", "prior"), WITH_PRIORS)
def test_a_form_handed_a_prior_uses_it(name, prior, monkeypatch, one_thread):
    PATCHES[prior](monkeypatch)
    with pytest.raises(PriorUsed):
        run(name)


def test_handed_and_forms_cover_the_registry():
    assert set(teachers.HANDED) == set(teachers._BUILT_IN)  # every built-in teacher says what it is handed
    assert all(set(handed) <= set(teachers.PRIORS) and len(set(handed)) == len(handed)
               for handed in teachers.HANDED.values())
    labels = [label for forms in teachers.FORMS.values() for label in forms]
    assert len(set(labels)) == len(labels) and set(labels) <= set(teachers.REGISTRY)
    for plain, forms in teachers.FORMS.items():
        assert forms[0] == plain and teachers.HANDED[plain] == ()  # the plain name is the blind form
        for label in forms:
            assert label == plain + "".join(f"+{prior}" for prior in teachers.HANDED[label])
        assert len({teachers.HANDED[label] for label in forms}) == len(forms)
        assert {teachers.SETTINGS[label] for label in forms} == {teachers.SETTINGS[plain]}
    assert set(teachers.SETTINGS) == set(labels)
    # Only the literature's forms are handed the symmetries or the model.
    assert {name for name, handed in teachers.HANDED.items() if {"symmetry", "model"} & set(handed)} <= set(labels)


@pytest.mark.parametrize("name", [label for forms in teachers.FORMS.values() for label in forms])
def test_a_form_is_built_with_exactly_the_priors_its_label_names(name):
    teacher = teachers.make(name, TINY, 10, SEED)
    assert teacher.symmetry == ("symmetry" in teachers.HANDED[name])
    assert getattr(teacher, "model", False) == ("model" in teachers.HANDED[name])


def test_no_teacher_module_holds_a_prior_under_a_name_of_its_own():
    """A name bound at import (``from curgen.world.symmetry import ACTION_MAP``) would escape the patches; and
    no teacher may hold the student or the CMDP, with which it could evaluate the student at no step's cost."""
    priors = {id(getattr(module, name)) for module, name in symmetry_carriers()}
    priors |= {id(getattr(gw, name)) for name in MODEL_CARRIERS}
    forbidden = {m.__name__ for m in (student, reference, fourrooms, cmdp)}
    for module in MODULES:
        for name, value in vars(module).items():
            assert id(value) not in priors, f"{module.__name__}.{name}"
            held = value.__name__ if isinstance(value, types.ModuleType) else getattr(value, "__module__", None)
            assert held not in forbidden, f"{module.__name__}.{name}"
