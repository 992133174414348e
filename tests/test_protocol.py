"""The information protocol (`curgen.teachers`' docstring, `HANDED`, `FORMS`): a teacher is labelled by what its
inputs encode, not by what it imports.

Two tests that a label cannot escape. First, each blind form runs through the experiments' harness in a fresh
process whose symmetry, map and model facts fail when a teacher reads them, guarded before curgen is imported
(tests/protocol_guard.py), and completes; each form handed a prior through the world's modules fails under the
guard of that prior alone, so the guards are seen to reach what they replace. Second, what each learned teacher
reads of a target (its features) is computed on targets and on their 8 images under the square's symmetries, the
curriculum mapped along: a form whose features are invariant, and not constant, is labelled ``symmetry``, since
the unseen room pair is then in its training distribution by construction, whatever it imports."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from curgen import catalog, cmdp, teachers
from curgen.config import RunConfig
from curgen.teachers import bandit, dqn_mc, factored, frame, representation, retrieval, stages, tscl
from curgen.teachers.shown import ShownDQN
from curgen.world import fourrooms, reference, student, symmetry
from curgen.world import gridworld as gw

GUARD = Path(__file__).with_name("protocol_guard.py")
TINY = RunConfig(seeds=1, interpolation_episodes=6, extrapolation_train_episodes=6, extrapolation_test_episodes=3,
                 zero_shot_tasks=2)
SEED = 100
"""A tuning seed (the reported runs' seeds are never run here)."""
LEARNED = tuple(name for name in teachers.HANDED if name not in teachers.FIXED)
"""Every built-in teacher that learns."""
BLIND = tuple(name for name in LEARNED if teachers.HANDED[name] == ())
ROWS = TINY.extrapolation_train_episodes * 2 + TINY.extrapolation_test_episodes + TINY.zero_shot_tasks
"""Rows of one teacher's tiny extrapolation and frozen zero-shot test."""


def guarded(priors: tuple[str, ...], names) -> dict[str, dict]:
    """Each teacher of ``names`` run in one fresh process with ``priors`` guarded: teacher -> its JSON line."""
    done = subprocess.run([sys.executable, str(GUARD), ",".join(priors), *names], capture_output=True, text=True,
                          timeout=600, cwd=Path(__file__).parents[1])
    assert done.returncode == 0, done.stderr[-2000:]
    found = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    return {line["teacher"]: line for line in found}


def test_every_blind_form_runs_with_every_prior_guarded(one_thread):
    got = guarded(("map", "model", "symmetry"), BLIND)
    assert set(got) == set(BLIND)
    for name, line in got.items():
        assert line.get("ok"), f"{name} is labelled blind but read {line.get('prior_used')}"
        assert line["rows"] == ROWS and line["teachers"] == [name]
        assert line["sources"]  # it chose sources, so its choosing ran, not only the target


def reads_through_modules(name: str, prior: str) -> bool:
    """Whether form ``name`` is built to read ``prior`` from the world's modules (and so must fail under its
    guard): every prior but a symmetry built into a teacher's features, which the invariance test sees."""
    if prior != "symmetry":
        return True
    return bool(getattr(teachers.make(name, TINY, 10, SEED), "symmetry", False))


@pytest.mark.parametrize("prior", ["map", "model", "symmetry"])
def test_the_guard_of_a_prior_stops_every_form_that_reads_it(prior, one_thread):
    names = [name for name in LEARNED if prior in teachers.HANDED[name] and reads_through_modules(name, prior)]
    assert names  # the guard is seen to reach at least one form
    got = guarded((prior,), names)
    for name in names:
        assert got[name]["prior_used"].startswith(f"{prior}:"), got[name]


USER_TEACHERS = {
    "at_run_time": "def choose(task):\n    s, g = (int(c) for c in gw.TASKS[task])\n"
                   "    return gw.room_distance(int(gw.ROOM_OF[s]), int(gw.ROOM_OF[g]))\n",
    "bound_at_import": "from curgen.world.gridworld import door_cell\n\n\ndef choose(task):\n    return 0\n",
    "array_at_import": "DISTANCE = [[gw.room_distance(a, b) for b in range(4)] for a in range(4)]\n\n\n"
                       "def choose(task):\n    return 0\n",
    "cached": "from functools import cache\n\n\n@cache\ndef door(room):\n    return gw.door_cell(room, room ^ 1)\n\n\n"
              "def choose(task):\n    return door(0)\n",
}
"""Ways a teacher in a file of its own could hold a map fact, each the body of its ``choose``."""
USER_FRAME = '''
import numpy as np
from curgen.cmdp import DYNAMIC, TARGET
from curgen.world import gridworld as gw

{body}

class Teacher:
    def __init__(self):
        self.label, self.learning, self.epsilon = "user", False, 0.0

    def act(self, obs, info, explore=True):
        choose(info["target"])
        return DYNAMIC if info["n_sources"] == 0 else TARGET

    def observe(self, obs, info, action, reward, next_obs, next_info, done):
        pass


def {name}(config, planned_episodes, seed):
    return Teacher()
'''


def test_the_guard_reaches_a_fact_however_a_teacher_holds_it(tmp_path, one_thread):
    specs = []
    for name, body in USER_TEACHERS.items():
        path = tmp_path / f"{name}.py"
        path.write_text(USER_FRAME.format(body=body, name=name))
        specs.append(f"{path}:{name}")
    got = guarded(("map",), specs)
    assert all(got[spec]["prior_used"].startswith("map:") for spec in specs), got
    assert all(line.get("ok") for line in guarded((), specs[:1]).values())  # unguarded, the same teacher runs


# --- what each learned teacher reads of a target, against its images under the square's symmetries ---


def _own(teacher, task: int, sources: tuple[int, ...]) -> list[int]:
    """The curriculum as the teacher's model codes it: in the target's canonical frame where it works there."""
    if getattr(teacher, "symmetry", False):
        return [int(symmetry.ACTION_MAP[frame.frame_of(task), a]) for a in sources]
    return list(sources)


def features(name: str, teacher, task: int, sources: tuple[int, ...]) -> np.ndarray:
    """What form ``name`` (built as ``teacher``) reads of target ``task`` after the curriculum ``sources``, from its
    module's own feature functions; the curriculum's own code (which sources, in its frame) is left out, since
    that is what a symmetry maps. The paper's DQN and its variants read the CMDP's observation of the target."""
    start, goal = (int(c) for c in gw.TASKS[task])
    if isinstance(teacher, stages.StagesTeacher):  # what it sees of a target: the representation, the goal's room
        return np.concatenate([teacher.shown(task), [teacher.goal_room(task)]])
    if isinstance(teacher, ShownDQN):
        return representation.vector(teacher.representation, task)
    if isinstance(teacher, factored.FactoredTeacher):
        target = factored.target_features(task, list(sources))[:-gw.N_SOURCES]  # without each source's presence
        return np.concatenate([target, factored.dynamic_features(list(sources), task)])
    if isinstance(teacher, dqn_mc.DQNMCTeacher):
        return dqn_mc.task_features(task, len(sources), teacher.symmetry)
    if isinstance(teacher, bandit.CurriculumBandit):
        return np.concatenate([[teacher.context(task)], teacher.covariates(task)])
    if isinstance(teacher, retrieval.RetrievalTeacher):
        key, group = teacher.key(task)
        return np.concatenate([key, [group]])
    if isinstance(teacher, tscl.TSCLTeacher):
        return np.array([teacher.context(np.zeros(gw.N_CELLS * gw.N_MOVES), task)[0]], dtype=np.float64)
    observation = np.array([*gw.coords(start), *gw.coords(goal)], dtype=np.float64)
    return np.zeros(0) if getattr(teacher.config, "goal_blind", False) else observation


def invariance(name: str, samples: int = 60, seed: int = 0) -> tuple[bool, bool]:
    """(invariant, varying) of form ``name``'s `features`: equal on every sampled target and curriculum and on
    their 7 other images; not the same for every target."""
    teacher = teachers.make(name, TINY, 10, SEED)
    rng = np.random.default_rng(seed)
    tasks = rng.choice(len(gw.TASKS), size=samples, replace=False)
    invariant, seen = True, set()
    for task in (int(t) for t in tasks):
        sources = tuple(int(a) for a in rng.integers(0, gw.N_SOURCES, size=rng.integers(0, 6)))
        here = features(name, teacher, task, sources)
        seen.add(here.tobytes())
        for g in range(1, symmetry.N_SYMMETRIES):
            image = features(name, teacher, symmetry.map_task(g, task), symmetry.map_curriculum(g, sources))
            invariant &= here.shape == image.shape and np.array_equal(here, image)
    return invariant, len(seen) > 1


@pytest.mark.parametrize("name", LEARNED)
def test_a_form_whose_features_are_invariant_under_the_symmetries_is_labelled_symmetry(name):
    invariant, varying = invariance(name)
    assert (invariant and varying) == ("symmetry" in teachers.HANDED[name])


def test_factored_reads_no_curriculum_code_but_its_presence_block():
    # The invariance test leaves out only the block of each world source's presence, which the teacher holds near
    # 0 because it cannot carry to a new room pair; every other target-stage and dynamic-stage feature is in it.
    assert factored.TARGET_DIM - gw.N_SOURCES == factored.GEOMETRY + factored.RELATIONAL + 2


def test_every_catalog_entry_is_built_by_its_factory_and_has_a_colour():
    """One entry per built-in teacher (`curgen.catalog.TEACHERS`): its factory is a callable of its module, a form
    is built with the keywords of the priors it is handed through its module, and every teacher has one colour,
    its own or that of the teacher it is a form of."""
    assert len(catalog.BY_NAME) == len(catalog.TEACHERS) and list(teachers.REGISTRY)[:len(catalog.TEACHERS)] \
        == [entry.name for entry in catalog.TEACHERS]
    for entry in catalog.TEACHERS:
        module, _, name = entry.factory.partition(":")
        assert callable(getattr(importlib.import_module(module), name)), entry.name
        if entry.form_of is not None:
            assert set(entry.kwargs) <= {"symmetry", "model"} and set(entry.kwargs) <= set(entry.handed)
        assert catalog.COLORS.get(entry.plain, "").startswith("#"), entry.name
        dqn = entry.kind in ("paper", "ablation", "tuned") or entry.name.startswith("dqn@")
        assert dqn == (entry.factory == catalog.DQN), entry.name
        assert (entry.kind == "fixed") == (entry.settings is None) == (entry.name in teachers.FIXED), entry.name
    colored = [entry.plain for entry in catalog.TEACHERS if entry.color is not None]
    assert len(colored) == len(set(colored))  # a teacher's forms share their one colour


def test_handed_and_forms_cover_the_registry():
    assert set(teachers.HANDED) == set(teachers._BUILT_IN)  # every built-in teacher says what it is handed
    assert all(set(handed) <= set(teachers.PRIORS) and len(set(handed)) == len(handed)
               for handed in teachers.HANDED.values())
    labels = [label for forms in teachers.FORMS.values() for label in forms]
    assert len(set(labels)) == len(labels) and set(labels) <= set(teachers.REGISTRY)
    for plain, forms in teachers.FORMS.items():
        for label in forms:  # a label names what it is handed, in PRIORS' order
            assert label == plain + "".join(f"+{prior}" for prior in teachers.HANDED[label])
        assert len({teachers.HANDED[label] for label in forms}) == len(forms)
        assert {teachers.SETTINGS[label] for label in forms} == {teachers.SETTINGS[forms[0]]}
        assert teachers.HANDED[forms[0]] == () or len(forms) == 1  # a blind form, if any, comes first
    # Beyond the forms, the representation study's learners other than the paper's DQN have settings of their own.
    represented = {t.name for t in catalog.TEACHERS if t.kind == "represented" and t.settings != "teacher"}
    assert set(teachers.SETTINGS) == set(labels) | represented
    assert all(list(handed) == [p for p in teachers.PRIORS if p in handed] for handed in teachers.HANDED.values())


@pytest.mark.parametrize("name", [label for forms in teachers.FORMS.values() for label in forms])
def test_a_form_is_built_with_the_frame_exactly_when_its_label_names_the_symmetries(name):
    teacher = teachers.make(name, TINY, 10, SEED)
    if not isinstance(teacher, factored.FactoredTeacher):  # no frame: its features are invariant by construction
        assert teacher.symmetry == ("symmetry" in teachers.HANDED[name])
    assert getattr(teacher, "model", False) == ("model" in teachers.HANDED[name])


def test_no_teacher_module_holds_the_student_or_the_cmdp():
    """With the student or the CMDP a teacher could evaluate the student at no step's cost."""
    forbidden = {m.__name__ for m in (student, reference, fourrooms, cmdp)}
    literature = dict.fromkeys(entry.module for entry in catalog.TEACHERS if entry.form_of is not None)
    for module in (importlib.import_module(name) for name in literature):
        for name, value in vars(module).items():
            held = value.__name__ if isinstance(value, types.ModuleType) else getattr(value, "__module__", None)
            assert held not in forbidden, f"{module.__name__}.{name}"
