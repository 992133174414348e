"""Teachers: every curriculum policy, learned or fixed, by name.

A teacher is a `curgen.cmdp.CurriculumPolicy`; ``REGISTRY`` maps its name to a factory
``(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy`` (``seed`` is the run's seed; the
factory derives the teacher's own seeds from it). `make` builds one by name and labels it with that name, which
is what the results' ``teacher`` column, the CLI's ``--teacher`` and the report read.

Adding a teacher is one module under ``curgen/teachers/`` with a factory, plus one line in ``REGISTRY``; a
teacher in a file of your own is `load`ed by ``python replicate.py --teacher FILE.py:FACTORY`` (README, "Add
your own teacher").

The DQN variants are factories over `TeacherConfig` overrides, so one class serves the paper's teacher and every
ablation variant; torch is imported only when a DQN is built, so the fixed curricula never load it.

What a teacher may know (the information protocol). A teacher is labelled by what its inputs encode, not by
what it imports. Every teacher may use, and a *blind* teacher uses only: the CMDP's observation (the student's
Q-table, the target's coordinates), its info and reward; which of the 4 rooms each cell lies in; each source
task's start and goal cells (for a static source, the room it starts in and the room it ends in). Distances
between cells computed from their coordinates alone (Manhattan, no walls) are of the observation. What a teacher
encodes beyond that is ``HANDED[name]``, in the words of ``PRIORS``, and its label carries each of them
("tscl+symmetry+model"): "symmetry" the square's 8 symmetries, through the canonical frame or through features
built to be invariant under them; "map" how the rooms connect (door cells, which rooms adjoin, room paths, room
distances, distances to doors), what the natural curriculum is designed from; "model" the world's transition
model or any evaluation of the student that costs no student step; "design" a curriculum designed by hand. A
teacher from the literature comes in forms (``FORMS``): its plain name is its blind form; a form handed priors
has its module's ``make`` called with their keyword set (``symmetry=True``, ``model=True``). A teacher whose
features encode a prior by construction has no blind form: `factored` reads door cells and room paths, and its
features are invariant under the square's symmetries, so its one form is ``factored+symmetry+map``.
tests/test_protocol.py runs every blind form in a fresh process whose symmetry, map and model facts fail when
used, and checks every feature-building teacher's features for invariance under the 8 symmetries.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from curgen.config import RunConfig
from curgen.seeding import curriculum_seed, teacher_seed
from curgen.teachers.base import CurriculumPolicy
from curgen.teachers.fixed import NaturalCurriculum, RandomCurriculum

Factory = Callable[[RunConfig, int, int], CurriculumPolicy]
"""(run config, CMDP episodes the run plans, run seed) -> a fresh policy."""


def dqn(**overrides) -> Factory:
    """A factory of the paper's two-stream DQN teacher (`curgen.teachers.dqn.DQNTeacher`) with the run's
    `TeacherConfig` and these field overrides, planning ``planned_episodes`` CMDP episodes of at most
    max_sources + 1 steps (the epsilon schedule's length)."""

    def factory(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
        import torch

        from curgen.teachers.stacked import dqn_teacher

        # One thread: at these sizes a second one only adds overhead, the runner's worker processes are the
        # parallelism, and a teacher's arithmetic then cannot depend on the machine's core count.
        torch.set_num_threads(1)
        max_sources = config.cmdp.max_sources
        # Inside curgen.teachers.lockstep.run a slot of a stack shared with the other seeds' teachers, else alone: the
        # same teacher, bit for bit, either way.
        return dqn_teacher(replace(config.teacher, **overrides), planned_steps=planned_episodes * (max_sources + 1),
                           seed=teacher_seed(seed), max_sources=max_sources)

    return factory


def natural(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
    """The hand-designed curriculum (`fixed.natural_actions`)."""
    return NaturalCurriculum()


def uniform(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
    """Uniformly random actions, seeded from the run seed."""
    return RandomCurriculum(curriculum_seed(seed))


def lazy(module: str, **priors: bool) -> Factory:
    """The ``make`` factory of a teacher module, imported when a teacher is first built (so the registry loads
    no teacher's dependencies, torch for one, until they are used), called with the keyword arguments
    ``priors``: what the form is handed (``symmetry=True``, ``model=True``; none for the blind form)."""

    def factory(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
        return importlib.import_module(module).make(config, planned_episodes, seed, **priors)

    return factory


PAPER_TUNED: dict[str, object] = {"mask_forced": True}
"""The `TeacherConfig` overrides of ``paper-tuned``: the paper's DQN given the tuning budget of the other teachers
on tuning seeds (10 settings on seeds 100..104, scripts/teachers-tuning.md, "The paper's DQN"), the setting that
won there. The paper's teacher itself keeps the paper's values."""


REGISTRY: dict[str, Factory] = {
    "paper": dqn(),
    "mask-forced": dqn(mask_forced=True),
    "time-aware": dqn(time_aware=True),
    "mask-forced+time-aware": dqn(mask_forced=True, time_aware=True),
    "slow-exploration": dqn(exploration_steps=3000),
    "learning-starts-1000": dqn(learning_starts=1000),
    "goal-blind": dqn(goal_blind=True),
    "paper-tuned": dqn(**PAPER_TUNED),
    "tscl": lazy("curgen.teachers.tscl"),
    "tscl+symmetry+model": lazy("curgen.teachers.tscl", symmetry=True, model=True),
    "curriculum-bandit": lazy("curgen.teachers.bandit"),
    "curriculum-bandit+symmetry": lazy("curgen.teachers.bandit", symmetry=True),
    "retrieval": lazy("curgen.teachers.retrieval"),
    "retrieval+symmetry": lazy("curgen.teachers.retrieval", symmetry=True),
    "dqn-mc": lazy("curgen.teachers.dqn_mc"),
    "dqn-mc+symmetry": lazy("curgen.teachers.dqn_mc", symmetry=True),
    "factored+symmetry+map": lazy("curgen.teachers.factored"),
    "natural": natural,
    "random": uniform,
}
"""Teacher name -> factory. The DQN variants after "paper" are the ablation's (paper.md, "Teacher ablation");
"goal-blind" zeroes the task stream's input: if it does as well, the goal encoding is not what generalises;
"paper-tuned" is the paper's DQN as tuned like the other teachers (``PAPER_TUNED``). Then the teachers from the
literature (paper.md, "Can other teachers do what the paper claims?"), each blind form followed by its form with
priors (``FORMS``); "factored+symmetry+map", a teacher built to generalize (`curgen.teachers.factored`); and the
curricula that are not learned."""


PRIORS: tuple[str, ...] = ("symmetry", "map", "model", "design")
"""The words of ``HANDED``: what a teacher can be handed beyond what the protocol gives every teacher."""


HANDED: dict[str, tuple[str, ...]] = {
    "paper": (),
    "mask-forced": (),
    "time-aware": (),
    "mask-forced+time-aware": (),
    "slow-exploration": (),
    "learning-starts-1000": (),
    "goal-blind": (),
    "paper-tuned": (),
    "tscl": (),
    "tscl+symmetry+model": ("symmetry", "model"),
    "curriculum-bandit": (),
    "curriculum-bandit+symmetry": ("symmetry",),
    "retrieval": (),
    "retrieval+symmetry": ("symmetry",),
    "dqn-mc": (),
    "dqn-mc+symmetry": ("symmetry",),
    "factored+symmetry+map": ("symmetry", "map"),
    "natural": ("design",),
    "random": (),
}
"""Built-in teacher name -> what its inputs encode beyond what the protocol gives every teacher (the module
docstring), in the words of ``PRIORS``: () nothing more (blind); "symmetry" the square's 8 symmetries
(`curgen.world.symmetry`, through the target's canonical frame `curgen.teachers.frame`, or features invariant
under them by construction), so what is learned on one target holds for its images; "map" how the rooms
connect (`gridworld.DOORS`, `door_cell`, `ADJACENT`, `room_distance`, `room_path`, `relation`); "model" the
world's transition model (`gridworld.SUCCESSORS`) or any evaluation of the student that costs no student step
(TSCL's `expected_steps`); "design" a curriculum designed by hand from the layout (the natural curriculum's
room path, `fixed.natural_actions`). A teacher `load`ed from a file is not in it: what it uses is its author's
to say."""


FIXED: tuple[str, ...] = ("natural", "random")
"""The curricula of the registry that do not learn; every other built-in teacher learns from its own runs."""


FORMS: dict[str, tuple[str, ...]] = {
    "tscl": ("tscl", "tscl+symmetry+model"),
    "curriculum-bandit": ("curriculum-bandit", "curriculum-bandit+symmetry"),
    "retrieval": ("retrieval", "retrieval+symmetry"),
    "dqn-mc": ("dqn-mc", "dqn-mc+symmetry"),
    "factored": ("factored+symmetry+map",),
}
"""A learned teacher's plain name -> the registry names of its forms. For a teacher from the literature the blind
one (its plain name) comes first; each other is the plain name followed by "+" and each of its ``HANDED``
priors. `factored`'s features encode the symmetries and the map by construction, so its one form carries both."""


SETTINGS: dict[str, str] = {
    "tscl": "tscl", "tscl+symmetry+model": "tscl",
    "curriculum-bandit": "bandit", "curriculum-bandit+symmetry": "bandit",
    "retrieval": "retrieval", "retrieval+symmetry": "retrieval",
    "dqn-mc": "dqn_mc", "dqn-mc+symmetry": "dqn_mc",
    "factored+symmetry+map": "factored",
}
"""Teacher name -> the RunConfig field holding its settings, for the teachers whose settings are not the DQN's
(`RunConfig.teacher`): a run of one of them is keyed by that field too (`curgen.run.units.unit_settings`).
Every form of a teacher reads the same field."""


def make(name: str, config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
    """A fresh teacher ``name`` for a run of ``planned_episodes`` CMDP episodes under run seed ``seed``,
    labelled ``name``."""
    if name not in REGISTRY:
        raise ValueError(f"teacher {name!r} is unknown: choose from {', '.join(REGISTRY)}, or give FILE.py:FACTORY")
    policy = REGISTRY[name](config, planned_episodes, seed)
    policy.label = name
    return policy


def resolve(spec: str) -> str:
    """The registry name of a teacher given as a name or as ``FILE.py:FACTORY`` (`load`ed first)."""
    if spec in REGISTRY:
        return spec
    if ":" not in spec:
        raise ValueError(f"teacher {spec!r} is unknown: choose from {', '.join(REGISTRY)}, or give FILE.py:FACTORY")
    return load(spec)


def load(spec: str) -> str:
    """Register the factory ``FACTORY`` of a Python file given as ``FILE.py:FACTORY`` under the name
    ``FACTORY``, and return that name. Loading the same spec again is a no-op, so worker processes can call it
    for every unit. Raises ValueError, one line, for a missing file, a file that fails to import, or a factory
    that is not there or not callable."""
    path_text, sep, name = spec.rpartition(":")
    path = Path(path_text)
    if not sep or not name.isidentifier() or path.suffix != ".py":
        raise ValueError(f"teacher {spec!r} is not allowed: give a registered name or FILE.py:FACTORY")
    if not path.is_file():
        raise ValueError(f"teacher {spec!r}: {str(path)!r} is not a file")
    module_name = f"curgen_user_teacher_{source_hash(path)}"
    module = sys.modules.get(module_name)
    if module is None:
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(loader_spec)
        try:
            loader_spec.loader.exec_module(module)
        except Exception as error:  # a user's file: report any failure in one line
            raise ValueError(f"teacher {spec!r}: importing {str(path)!r} failed: "
                             f"{type(error).__name__}: {error}") from None
        sys.modules[module_name] = module
    factory = getattr(module, name, None)
    if not callable(factory):
        raise ValueError(f"teacher {spec!r}: {str(path)!r} defines no callable {name!r}")
    if name in _BUILT_IN:
        raise ValueError(f"teacher {spec!r}: {name!r} is a built-in teacher's name; rename the factory")
    REGISTRY[name] = factory
    return name


def source_hash(path: Path) -> str:
    """12 hex digits of SHA-256 of a file's bytes: a user teacher's part of its results' cache keys."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]


_BUILT_IN = frozenset(REGISTRY)
