"""Teachers: every curriculum policy, learned or fixed, by name.

A teacher is a `curgen.cmdp.CurriculumPolicy`; ``REGISTRY`` maps its name to a factory
``(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy`` (``seed`` is the run's seed; the
factory derives the teacher's own seeds from it). `make` builds one by name and labels it with that name, which
is what the results' ``teacher`` column, the CLI's ``--teacher`` and the report read.

Every built-in teacher is one entry of `curgen.catalog.TEACHERS`, and ``REGISTRY``, ``HANDED``, ``FORMS``,
``SETTINGS`` and ``FIXED`` are views of it. Adding one is a module under ``curgen/teachers/`` with a
``make(config, planned_episodes, seed, **kwargs)`` and one entry there per form, as TSCL's two are::

    Teacher("tscl", "curgen.teachers.tscl:make", "literature", "#1f77b4", form_of="tscl", settings="tscl"),
    Teacher("tscl+symmetry+model", "curgen.teachers.tscl:make", "literature",
            kwargs={"symmetry": True, "model": True}, handed=("symmetry", "model"), form_of="tscl", settings="tscl"),

(and, if it has settings of its own, their frozen config class and a `curgen.config.RunConfig` field). A
teacher in a file of your own is `load`ed by ``python replicate.py --teacher FILE.py:FACTORY`` (README, "Add
your own teacher").

A factory is named by a string and imported when a teacher is first built, so this module imports no teacher's
code: the fixed curricula never load torch, and a unit's key hashes only the modules of the teachers it runs
(`curgen.run.units`). The DQN variants are one factory (`curgen.teachers.stacked.make`) over `TeacherConfig`
overrides, so one class serves the paper's teacher and every ablation variant.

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
import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path

from curgen.catalog import PAPER_TUNED, PRIORS, TEACHERS
from curgen.config import RunConfig
from curgen.teachers.base import CurriculumPolicy

__all__ = ["FIXED", "FORMS", "HANDED", "PAPER_TUNED", "PRIORS", "REGISTRY", "SETTINGS", "Factory", "dqn", "lazy",
           "load", "make", "resolve", "source_hash"]

Factory = Callable[[RunConfig, int, int], CurriculumPolicy]
"""(run config, CMDP episodes the run plans, run seed) -> a fresh policy."""


def lazy(spec: str, **kwargs) -> Factory:
    """The factory of ``spec``, "module:callable" (a `curgen.catalog.Teacher`'s ``factory``), imported when a teacher is
    first built (so the registry loads no teacher's dependencies, torch for one, until they are used), and called
    as ``callable(config, planned_episodes, seed, **kwargs)``: a form's priors (``symmetry=True``,
    ``model=True``) or a DQN variant's `TeacherConfig` overrides."""
    module, _, name = spec.partition(":")

    def factory(config: RunConfig, planned_episodes: int, seed: int) -> CurriculumPolicy:
        return getattr(importlib.import_module(module), name)(config, planned_episodes, seed, **kwargs)

    return factory


def dqn(**overrides) -> Factory:
    """A factory of the paper's two-stream DQN teacher (`curgen.teachers.stacked.make`) with the run's
    `TeacherConfig` and these field overrides."""
    return lazy("curgen.teachers.stacked:make", **overrides)


REGISTRY: dict[str, Factory] = {t.name: lazy(t.factory, **t.kwargs) for t in TEACHERS}
"""Teacher name -> factory: every entry of `curgen.catalog.TEACHERS`, in its order, and any teacher `load`ed from
a file."""


HANDED: dict[str, tuple[str, ...]] = {t.name: t.handed for t in TEACHERS}
"""Built-in teacher name -> what its inputs encode beyond what the protocol gives every teacher (the module
docstring), in the words of ``PRIORS``: () nothing more (blind); "symmetry" the square's 8 symmetries
(`curgen.world.symmetry`, through the target's canonical frame `curgen.teachers.frame`, or features invariant
under them by construction), so what is learned on one target holds for its images; "map" how the rooms
connect (`gridworld.DOORS`, `door_cell`, `ADJACENT`, `room_distance`, `ROOM_DISTANCE`, `room_path`,
`relation`); "model" the world's transition model (`gridworld.SUCCESSORS`) or any evaluation of the student
that costs no student step (TSCL's `expected_steps`); "design" a curriculum designed by hand from the layout
(the natural curriculum's room path, `fixed.natural_actions`). A teacher `load`ed from a file is not in it: what
it uses is its author's to say."""


FIXED: tuple[str, ...] = tuple(t.name for t in TEACHERS if t.kind == "fixed")
"""The curricula of the registry that do not learn; every other built-in teacher learns from its own runs."""


FORMS: dict[str, tuple[str, ...]] = {
    plain: tuple(t.name for t in TEACHERS if t.form_of == plain)
    for plain in dict.fromkeys(t.form_of for t in TEACHERS if t.form_of is not None)
}
"""A learned teacher's plain name -> the registry names of its forms. For a teacher from the literature the blind
one (its plain name) comes first; each other is the plain name followed by "+" and each of its ``HANDED``
priors. `factored`'s features encode the symmetries and the map by construction, so its one form carries both."""


SETTINGS: dict[str, str] = {t.name: t.settings for t in TEACHERS if t.settings not in (None, "teacher")}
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
    that is not there or not callable, or that declares what it is handed (its attribute ``handed``: a tuple of
    words of ``PRIORS``, () for a blind teacher; what the manifest records, `curgen.run.provenance`) in other
    words."""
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
    handed = getattr(factory, "handed", None)
    if handed is not None and (not isinstance(handed, tuple) or any(p not in PRIORS for p in handed)):
        raise ValueError(f"teacher {spec!r}: {name}.handed = {handed!r} is not a tuple of the priors "
                         f"{', '.join(PRIORS)} (() for a blind teacher)")
    REGISTRY[name] = factory
    return name


def source_hash(path: Path) -> str:
    """12 hex digits of SHA-256 of a file's bytes: a user teacher's part of its results' cache keys."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]


_BUILT_IN = frozenset(REGISTRY)
