"""Units of work, one per (experiment, reading, seed): the plan, the cache key of each, and the integrity of
its file.

- A unit's key hashes everything that determines its CSV: experiment, reading, seed, the student, teacher and
  CMDP configs, the RunConfig fields the experiment reads (`Experiment.fields`), and its experiment's code
  (`experiment_code`): the code, docstrings and comments left out, of every module of the package that the
  experiment's function imports statically (curgen/studies/experiments.py and all it imports, function-local
  imports included), of each teacher the experiment builds (`Experiment.teachers`: its catalog entry's module and
  all that imports; the registry names its factories by strings, so it imports none of them), and the stored
  schema; a user's teacher file is hashed whole (`curgen.teachers.source_hash`). So a run with other settings or
  other computing code never reuses stale results, editing one teacher's module recomputes the units of the
  experiments that build that teacher and no other, editing the student or the episode loop recomputes every
  unit, and a change to how results are read, reported or drawn (a colour of the catalog included) recomputes
  nothing.
- A unit file is valid only with the schema's header, the row count its config implies and the SHA-256
  recorded beside it when it was written; anything else is reported in one line and recomputed.
"""

from __future__ import annotations

import ast
import hashlib
import json
import runpy
from collections import Counter
from dataclasses import asdict, dataclass, is_dataclass
from functools import cache
from pathlib import Path

from curgen import catalog
from curgen.config import RunConfig
from curgen.results import SCHEMAS, stored, write_atomic
from curgen.studies.experiments import EXPERIMENTS
from curgen.studies.search import n_curricula
from curgen.teachers import SETTINGS, source_hash

PACKAGE = Path(__file__).resolve().parents[1]


@dataclass(frozen=True, order=True)
class Unit:
    """One unit of work: an experiment under one reading (for the sensitivity sweep, one goal reward) and
    seed."""

    experiment: str
    reading: str
    seed: int

    @property
    def label(self) -> str:
        return f"{self.experiment} {self.reading} seed {self.seed}"


def plan(config: RunConfig, experiments) -> list[Unit]:
    """Every unit of ``experiments`` (names in EXPERIMENTS) under ``config``, in assembly order: experiment,
    then reading, then seed."""
    return [Unit(name, reading, seed) for name in experiments
            for reading in EXPERIMENTS[name].readings(config) for seed in EXPERIMENTS[name].seeds(config)]


TEACHER_FIELDS = ("policy", "only_teacher")
"""The RunConfig fields that name a teacher an experiment runs, where they are among its `Experiment.fields`: a name
in `curgen.teachers.REGISTRY` or FILE.py:FACTORY, or None (only_teacher: the experiment's own teachers)."""


def named_teachers(experiment: str, config: RunConfig) -> dict[str, str]:
    """Field of TEACHER_FIELDS -> the teacher it names, for the fields ``experiment`` reads that name one."""
    fields_read = EXPERIMENTS[experiment].fields
    return {field: getattr(config, field) for field in TEACHER_FIELDS
            if field in fields_read and getattr(config, field) is not None}


MAX_LOCKSTEP = 5
"""Most units run side by side in one process. Stacking pays for a few: a 400-episode interpolation of 20 units
on 2 workers ran about a fifth faster with at most 3 or 5 side by side than one at a time, and slower again with
10, whose stacked tensors no longer fit the caches; each added unit also costs 16 MB of replay buffer."""


def batches(todo: list[Unit], config: RunConfig, workers: int) -> list[tuple[Unit, ...]]:
    """``todo`` cut into what one worker computes at a time: the units of one (experiment, reading) of a
    `curgen.studies.experiments.Experiment.lockstep` experiment together (`curgen.teachers.lockstep.run`), in as
    few batches of consecutive seeds as keep ``workers`` busy and none above MAX_LOCKSTEP; every other unit alone.
    Batches side by side first (they are the long ones), each in plan order. A user's teacher file never runs side
    by side: nothing promises that its code is safe in threads."""
    groups: dict[tuple[str, str], list[Unit]] = {}
    single = []
    for unit in todo:
        experiment = EXPERIMENTS[unit.experiment]
        own_teacher = any(":" in name for name in named_teachers(unit.experiment, config).values())
        if experiment.lockstep and not own_teacher:
            groups.setdefault((unit.experiment, unit.reading), []).append(unit)
        else:
            single.append((unit,))
    per_experiment = Counter(experiment for experiment, _ in groups)
    together = []
    for (experiment, _), units in groups.items():
        parts = max(-(-len(units) // MAX_LOCKSTEP), -(-workers // per_experiment[experiment]))
        parts = min(parts, len(units))
        size, extra = divmod(len(units), parts)
        start = 0
        for part in range(parts):
            end = start + size + (part < extra)
            together.append(tuple(units[start:end]))
            start = end
    return together + single


PRESENTATION = ("analysis", "report", "run")
"""Folders of the package whose code never enters a unit's rows: they read results (analysis, report) or schedule
and record the computing (run). What the runner does to a frame's bytes is the stored schema's, hashed below."""


def _code_tree(path: Path) -> ast.Module:
    """A module's syntax tree with every docstring removed (module, class, function and attribute docstrings);
    comments are not in a syntax tree at all."""
    return _strip_docstrings(ast.parse(path.read_bytes()))


def _strip_docstrings(tree: ast.Module) -> ast.Module:
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            node.body = [s for s in node.body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant)
                                                      and isinstance(s.value.value, str))] or [ast.Pass()]
    return tree


def _code_text(path: Path) -> bytes:
    """A module's code without its docstrings and comments (the dump of `_code_tree`), so that editing prose
    never recomputes a unit while any change to what runs does."""
    return _parsed(path.read_bytes())[0]


@cache
def _parsed(source: bytes) -> tuple[bytes, tuple[tuple[str, int, tuple[str, ...]], ...]]:
    """(the code text of a module's source, its import statements as (module, level, names) with module '' for
    ``import a.b`` and names the modules it names), each source parsed once per process."""
    tree = ast.parse(source)
    statements = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            statements.append(("", 0, tuple(alias.name for alias in node.names)))
        elif isinstance(node, ast.ImportFrom):
            statements.append((node.module or "", node.level, tuple(alias.name for alias in node.names)))
    return ast.dump(_strip_docstrings(tree)).encode(), tuple(statements)


def computing_modules(package: Path = PACKAGE) -> list[Path]:
    """The modules whose code a unit's rows depend on: every ``.py`` of the package (world, cmdp, teachers,
    studies, config, seeding, and any module added later) but those of PRESENTATION and `curgen.results`, whose
    part is its stored schema (`schema_code`), sorted."""
    package = Path(package)
    return [path for path in sorted(package.rglob("*.py"))
            if path.relative_to(package).parts[0] not in PRESENTATION and path.name != "__main__.py"
            and path.relative_to(package).as_posix() != "results.py"]


SCHEMA_NAMES = ("_TASK_COLUMNS", "SCHEMAS", "TASK_DERIVED", "SCHEMA_OF", "EPISODE_SUMS", "derived", "stored",
                "conform", "to_csv_bytes")
"""What of `curgen.results` shapes a unit's bytes: the schemas, and the code that conforms a frame to them and
writes it."""


def schema_code(package: Path = PACKAGE) -> bytes:
    """The code of SCHEMA_NAMES in ``package``/results.py, docstrings left out, in file order."""
    tree = _code_tree(Path(package) / "results.py")
    kept = [node for node in tree.body
            if (isinstance(node, ast.FunctionDef) and node.name in SCHEMA_NAMES)
            or (isinstance(node, ast.Assign | ast.AnnAssign) and _target(node) in SCHEMA_NAMES)]
    return ast.dump(ast.Module(body=kept, type_ignores=[])).encode()


def _target(node: ast.Assign | ast.AnnAssign) -> str | None:
    target = node.targets[0] if isinstance(node, ast.Assign) else node.target
    return target.id if isinstance(target, ast.Name) else None


def code_version(package: Path | None = None) -> str:
    """Hash of the code any unit's rows may depend on, 12 hex digits: `computing_modules` (relative path and code
    without docstrings or comments) and `schema_code`; the manifest records it beside each run. Editing the
    report, the analysis, the figures, a docstring or the CLI's help leaves it as it is. A unit's key hashes
    less: its experiment's code (`experiment_code`).
    ``package``: a copy of the package to hash (default: this one, hashed once per process)."""
    return _installed_code_version() if package is None else _hash_code(Path(package))


@cache
def _installed_code_version() -> str:
    return _hash_code(PACKAGE)


def _hash_code(package: Path) -> str:
    digest = hashlib.sha256()
    for path in computing_modules(package):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + _code_text(path) + b"\0")
    digest.update(schema_code(package))
    return digest.hexdigest()[:12]


ROOT = "curgen.studies.experiments"
"""The module of every experiment's function: the root of every experiment's import closure."""
LOCKSTEP = "curgen.teachers.lockstep"
"""The module that runs a `curgen.studies.experiments.Experiment.lockstep` experiment's units side by side (the
runner calls it, which the closure from ROOT does not see)."""
UNHASHED = ("curgen.results", "curgen.catalog")
"""Modules a closure reaches whose part in the key is not their code: the stored schema's (`schema_code`), and the
catalog entries of the teachers an experiment builds (`catalog_code`: its colours are the figures')."""


def module_file(module: str, package: Path) -> Path | None:
    """The file of the dotted ``module`` in ``package`` (for curgen's teachers.tscl, package/teachers/tscl.py; for a
    package, its __init__.py), or None if it is not a module of it."""
    parts = module.split(".")
    if parts[0] != "curgen":
        return None
    base = Path(package).joinpath(*parts[1:])
    for path in (base.with_suffix(".py") if len(parts) > 1 else None, base / "__init__.py"):
        if path is not None and path.is_file():
            return path
    return None


def _module_name(path: Path, package: Path) -> str:
    parts = path.relative_to(package).with_suffix("").parts
    return ".".join(("curgen", *(parts[:-1] if parts[-1] == "__init__" else parts)))


def imported(path: Path, package: Path) -> list[str]:
    """The modules of ``package`` that the file ``path`` imports statically, at module level or inside a
    function, and the packages above each (importing curgen.teachers.tscl runs curgen/teachers/__init__.py);
    ``from curgen.teachers import frame`` imports curgen.teachers.frame if that is a module. A module named by a
    string (`curgen.teachers.lazy`) is not among them: the experiments name the teachers they build."""
    package = Path(package)
    inside = path.is_relative_to(package)
    here = _module_name(path, package).split(".") if inside else []
    if inside and path.name != "__init__.py":
        here = here[:-1]
    found = []
    for base, level, names in _parsed(path.read_bytes())[1]:
        if not base and not level:  # import a.b, c
            found += names
            continue
        if level:
            base = ".".join([*here[:len(here) - level + 1], *([base] if base else [])])
        found += [base, *(f"{base}.{name}" for name in names)]
    modules = []
    for name in found:
        parts = name.split(".")
        modules += [".".join(parts[:n]) for n in range(1, len(parts) + 1)]
    return [name for name in dict.fromkeys(modules) if module_file(name, package) is not None]


def import_closure(roots, package: Path = PACKAGE) -> list[str]:
    """The modules of ``package`` that importing ``roots`` runs, sorted: the roots that are its modules and every
    module they import, transitively (`imported`). A root is a dotted module name, or the path of a file (a user's
    teacher) whose imports are followed and whose own code is not among them."""
    package = Path(package)
    seen: set[str] = set()
    todo = [(root, module_file(root, package)) if isinstance(root, str) else (None, Path(root)) for root in roots]
    while todo:
        name, path = todo.pop()
        if path is None or (name is not None and name in seen):
            continue
        if name is not None:
            seen.add(name)
        todo += [(module, module_file(module, package)) for module in imported(path, package) if module not in seen]
    return sorted(seen)


def catalog_code(names, package: Path = PACKAGE) -> bytes:
    """What of ``package``/catalog.py computes the rows of the built-in teachers ``names``: each entry's name,
    factory, keyword arguments and settings field (its colour, priors and form are read by the figures and the
    report only)."""
    entries = {t.name: t for t in runpy.run_path(str(Path(package) / "catalog.py"))["TEACHERS"]}
    return json.dumps([(n, entries[n].factory, entries[n].kwargs, entries[n].settings) for n in names
                       if n in entries], sort_keys=True, default=repr).encode()


def experiment_roots(experiment: str, config: RunConfig) -> tuple[tuple[str | Path, ...], tuple[str, ...]]:
    """(the roots of ``experiment``'s import closure under ``config``, the built-in teachers it builds): ROOT,
    LOCKSTEP for a lockstep experiment, and for each teacher it builds its catalog entry's module, or its file
    for FILE.py:FACTORY. A teacher of neither kind (one registered at run time) roots every computing module."""
    e = EXPERIMENTS[experiment]
    roots: list[str | Path] = [ROOT, *([LOCKSTEP] if e.lockstep else [])]
    built_in = []
    for name in e.teachers(config):
        if name in catalog.BY_NAME:
            roots.append(catalog.BY_NAME[name].module)
            built_in.append(name)
        elif ":" in name:
            roots.append(Path(name.rpartition(":")[0]).resolve())
        else:
            roots += [_module_name(path, PACKAGE) for path in computing_modules(PACKAGE)]
    return tuple(roots), tuple(built_in)


def experiment_code(experiment: str, config: RunConfig, package: Path | None = None) -> str:
    """Hash of the code ``experiment``'s rows depend on under ``config``, 12 hex digits: every module of
    `import_closure` of `experiment_roots` (relative path and code without docstrings or comments) but UNHASHED,
    `schema_code`, and the `catalog_code` of its built-in teachers. ``package``: a copy of the package to hash
    (default: this one, each closure hashed once per process)."""
    roots, built_in = experiment_roots(experiment, config)
    if package is None:
        return _installed_experiment_code(roots, built_in)
    return _hash_closure(roots, built_in, Path(package))


@cache
def _installed_experiment_code(roots: tuple, built_in: tuple[str, ...]) -> str:
    return _hash_closure(roots, built_in, PACKAGE)


def _hash_closure(roots: tuple, built_in: tuple[str, ...], package: Path) -> str:
    digest = hashlib.sha256()
    for name in import_closure(roots, package):
        if name in UNHASHED:
            continue
        path = module_file(name, package)
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + _code_text(path) + b"\0")
    digest.update(schema_code(package))
    digest.update(catalog_code(built_in, package))
    return digest.hexdigest()[:12]


def unit_settings(unit: Unit, config: RunConfig) -> dict:
    """Everything that determines a unit's CSV, as plain JSON-able data. A field at None is left out: None is a
    field's "not set" (only_teacher's: the experiment's own teachers) and keys nothing."""
    experiment = EXPERIMENTS[unit.experiment]
    settings = {"experiment": unit.experiment, "reading": unit.reading, "seed": unit.seed,
                "student": asdict(config.student_for(unit.reading)), "teacher": asdict(config.teacher),
                "cmdp": asdict(config.cmdp),
                **{f: _plain(getattr(config, f)) for f in experiment.fields if getattr(config, f) is not None},
                "code": experiment_code(unit.experiment, config)}
    for field, name in named_teachers(unit.experiment, config).items():
        own = SETTINGS.get(name)
        if own is not None:  # a teacher from the literature: its own settings are inputs too
            settings[own] = asdict(getattr(config, own))
        elif ":" in name:  # a file's code is not in `experiment_code`, which follows only its imports
            settings[f"{field}_source"] = source_hash(Path(name.rpartition(":")[0]))
    return settings


def _plain(value):
    return asdict(value) if is_dataclass(value) else value


def unit_key(unit: Unit, config: RunConfig) -> str:
    """16 hex digits hashing `unit_settings`."""
    text = json.dumps(unit_settings(unit, config), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def unit_path(results_dir: Path, unit: Unit, config: RunConfig) -> Path:
    """Where a unit's CSV lives: results_dir/units/<experiment>/<reading>-seed<seed>-<key>.csv, its stored
    columns uncompressed (the run's working files; the experiment's .csv.gz is assembled from them)."""
    return (Path(results_dir) / "units" / unit.experiment
            / f"{unit.reading}-seed{unit.seed}-{unit_key(unit, config)}.csv")


def expected_rows(unit: Unit, config: RunConfig) -> int:
    """Rows a complete CSV of ``unit`` has."""
    return EXPERIMENTS[unit.experiment].rows(config, unit.reading)


TRAININGS_PER_EPISODE = 5
"""Student trainings of a CMDP episode, roughly: a few sources, the target and the paired target-only run."""
TEACHER_STEP_COST = 20
"""What a torch teacher's steps and gradient steps add to an episode, in student trainings: on one core, a
teacher's share of an episode takes about twenty times a student training."""
SEARCH_TRAINING_COST = 3
"""A search training, in the trainings of a CMDP episode: the search trains sources and targets from a fresh or
a one-source Q-table, which take longer to converge than a curriculum's later tasks: a search unit took about
three times a teachers-study unit whose expected cost without this factor was about equal."""


def expected_cost(unit: Unit, config: RunConfig) -> float:
    """A unit's expected computing time in student trainings, for the time left that a run's progress shows: a
    baseline row is one training, a curriculum row one episode (TRAININGS_PER_EPISODE, plus TEACHER_STEP_COST
    where the experiment's teachers are torch networks), and the search's its trainings (SEARCH_TRAINING_COST
    each): every curriculum prefix and target of stage 1 on every stage-1 seed, and its candidates on every
    stage-2 seed. Only ratios matter."""
    experiment = EXPERIMENTS[unit.experiment]
    rows = expected_rows(unit, config)
    if experiment.schema == "baseline":
        return float(rows)
    if experiment.schema == "search":
        s = config.search
        tasks = 3 * s.tasks_per_relation + s.test_tasks
        stage1 = tasks * len(s.stage1_seeds) * 2 * n_curricula(s.max_sources)
        stage2 = len(s.stage2_seeds) * tasks * (3 + s.top) * TRAININGS_PER_EPISODE
        return float(SEARCH_TRAINING_COST * (stage1 + stage2))
    if experiment.episodes is not None:
        rows = experiment.episodes(config, unit.reading)
    return rows * (TRAININGS_PER_EPISODE + (TEACHER_STEP_COST if experiment.torch else 0))


def schema_of(experiment: str) -> dict[str, str]:
    """Schema of the CSV of ``experiment``."""
    return SCHEMAS[EXPERIMENTS[experiment].schema]


def _checksum_path(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def check_unit(path: Path, unit: Unit, config: RunConfig) -> str | None:
    """None if ``path`` holds a complete, undamaged CSV of ``unit``; else the problem, in one line.

    Complete: the schema's header, one line per expected row, and the SHA-256 recorded beside it when it was
    written (so any damaged byte is caught, not only truncation), all checked on the bytes, without parsing.
    """
    try:
        data = path.read_bytes()
        recorded = _checksum_path(path).read_text().strip()
    except FileNotFoundError as error:
        return f"{error.filename}: file not found"
    header = ",".join(stored(schema_of(unit.experiment))).encode() + b"\n"
    if not data.startswith(header):
        return f"{path}: the header does not match the schema of {unit.experiment}"
    rows = data.count(b"\n") - 1
    if rows != expected_rows(unit, config) or not data.endswith(b"\n"):
        return f"{path}: {rows} complete rows, expected {expected_rows(unit, config)}"
    if hashlib.sha256(data).hexdigest() != recorded:
        return f"{path}: the content does not match its recorded checksum"
    return None


def write_unit(path: Path, data: bytes) -> None:
    """Write a unit's CSV and then its checksum, each atomically: a unit is complete only when both are. The
    checksum needs no fsync of its own: losing it in a crash only makes the unit be recomputed."""
    _checksum_path(path).unlink(missing_ok=True)
    write_atomic(path, data)
    write_atomic(_checksum_path(path), (hashlib.sha256(data).hexdigest() + "\n").encode(), durable=False)


def remove_stale_temporaries(results_dir: Path) -> None:
    """Delete temp files a killed run left behind (write_atomic names them .<name>.*.tmp)."""
    units = Path(results_dir) / "units"
    if units.is_dir():
        for tmp in units.glob("*/.*.tmp"):
            tmp.unlink(missing_ok=True)
