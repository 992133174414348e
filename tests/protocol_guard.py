"""Run teachers through the experiments' harness in a process whose priors fail when a teacher reads them.

``python tests/protocol_guard.py PRIORS NAME [NAME ...]`` guards the priors named in PRIORS (comma-separated, of
`FACTS`' keys) and runs each teacher NAME on a tiny extrapolation and a tiny frozen zero-shot test, then prints one
JSON line per teacher: ``{"teacher": NAME, "ok": true, "rows": n, "sources": bool}``, or ``{"teacher": NAME,
"prior_used": "..."}`` where the teacher read a guarded fact.

The guard is installed before curgen is imported, so it reaches every way a teacher could hold a fact: a module
attribute read at run time (``gw.door_cell``), a name bound at import (``from curgen.world.gridworld import
DOORS``), an array computed at import from a fact, a result cached in an earlier call. It works on modules, not
on values: each module that holds a prior gets a module class whose attribute lookup fails when the code looking
the name up is a teacher's (its module is under ``curgen.teachers`` or is a teacher loaded from a file), while the
world, the CMDP and the experiments read the same names as usual, and a module's own functions read its globals
directly. The symmetry prior's own home, `curgen.teachers.frame`, may read the world's facts it is built from;
a teacher reading the frame is a teacher reading the symmetries.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import json
import sys
import types

FACTS: dict[str, dict[str, tuple[str, ...]]] = {
    "map": {"curgen.world.gridworld": ("DOORS", "ADJACENT", "DOOR_OFFSET", "door_cell", "room_distance",
                                       "ROOM_DISTANCE", "room_path", "relation", "pair_relation")},
    "model": {"curgen.world.gridworld": ("SUCCESSORS", "target_task", "static_source", "dynamic_source"),
              "curgen.teachers.tscl": ("expected_steps", "_expected_steps", "proxy")},
    "symmetry": {"curgen.world.symmetry": ("*",), "curgen.teachers.frame": ("*",)},
}
"""Prior -> module -> the names in it that carry the prior ("*": every public name). The map is how the rooms
connect; the model the world's dynamics and TSCL's evaluations of the student at no step's cost; the symmetries
their maps and the canonical frame built from them. Every private name of the world (``_successors``) is guarded
under any prior: no teacher may read it."""
HOMES = frozenset({"curgen.teachers.frame"})
"""Modules under curgen.teachers that are a prior's implementation, not a teacher: they may read the world."""
SELF_CALLED = {"curgen.teachers.tscl"}
"""Modules whose guarded names are called from within the module itself (a global lookup, which no module class
sees): those names are replaced by functions that fail."""


class PriorUsed(BaseException):
    """A teacher read a guarded prior. Not an Exception, so that no ``except Exception`` on its way (a user
    teacher's import is reported in one line) turns it into another error."""


def is_teacher(module_name: str) -> bool:
    return ((module_name.startswith("curgen.teachers.") or module_name.startswith("curgen_user_teacher_"))
            and module_name not in HOMES)


class Guarded(types.ModuleType):
    """A module whose guarded names (``__guarded__``: name -> prior) fail when a teacher's code looks them up."""

    def __getattribute__(self, attribute: str):
        guarded = types.ModuleType.__getattribute__(self, "__dict__").get("__guarded__", {})
        prior = guarded.get(attribute) or guarded.get("*" if not attribute.startswith("_") else "", None)
        if prior is not None:
            reader = sys._getframe(1).f_globals.get("__name__", "")
            if is_teacher(reader):
                name = types.ModuleType.__getattribute__(self, "__name__")
                raise PriorUsed(f"{prior}: {reader} read {name}.{attribute}")
        return types.ModuleType.__getattribute__(self, attribute)


def failing(prior: str, name: str):
    def fail(*args, **kwargs):
        raise PriorUsed(f"{prior}: {name} called")

    return fail


def guard(module: types.ModuleType, priors: list[str]) -> None:
    """Install the guards of ``priors`` on a module that has just executed."""
    table = {}
    for prior in priors:
        for name in FACTS[prior].get(module.__name__, ()):
            table[name] = prior
    if module.__name__ == "curgen.world.gridworld":
        for name in vars(module):
            if name.startswith("_") and not name.startswith("__"):
                table.setdefault(name, "a private name of the world")
    if not table:
        return
    if module.__name__ in SELF_CALLED:
        for name, prior in table.items():
            setattr(module, name, failing(prior, f"{module.__name__}.{name}"))
    module.__dict__["__guarded__"] = table
    module.__class__ = Guarded


class Finder(importlib.abc.MetaPathFinder):
    """Finds curgen's modules as usual and guards each after it executes."""

    def __init__(self, priors: list[str]) -> None:
        self.priors = priors
        self.modules = {module for prior in priors for module in FACTS[prior]} | {"curgen.world.gridworld"}

    def find_spec(self, fullname, path, target=None):
        if fullname not in self.modules:
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        loader, priors = spec.loader, self.priors
        run = loader.exec_module

        def exec_module(module):
            run(module)
            guard(module, priors)

        loader.exec_module = exec_module
        return spec


def main(argv: list[str]) -> None:
    priors = [p for p in argv[0].split(",") if p]
    unknown = set(priors) - set(FACTS)
    if unknown:
        raise SystemExit(f"priors {sorted(unknown)} are unknown: choose from {sorted(FACTS)}")
    sys.meta_path.insert(0, Finder(priors))
    import pandas as pd

    from curgen import teachers
    from curgen.config import RunConfig
    from curgen.studies import experiments as ex

    config = RunConfig(seeds=1, interpolation_episodes=6, extrapolation_train_episodes=6,
                       extrapolation_test_episodes=3, zero_shot_tasks=2)
    seed = 100  # a tuning seed: the reported runs' seeds are never run here
    for spec in argv[1:]:
        name = spec
        try:
            name = teachers.resolve(spec)  # a teacher in a file of its own is imported here, guarded
            df = pd.concat([ex.run_extrapolation(config, "goal-reward", seed, name),
                            ex.run_frozen(config, "goal-reward", seed, name)], ignore_index=True)
        except PriorUsed as error:
            print(json.dumps({"teacher": spec, "prior_used": str(error)}), flush=True)
            continue
        print(json.dumps({"teacher": spec, "ok": True, "rows": len(df), "teachers": sorted(set(df["teacher"])),
                          "sources": bool((df["n_sources"] > 0).any())}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
