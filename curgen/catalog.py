"""The built-in teachers, one `Teacher` entry each in ``TEACHERS``: its name, what builds it, what it is handed
beyond the information protocol, the teacher it is a form of, the RunConfig field of its settings, and its
colour in every figure.

Pure data, importing nothing of curgen, so every layer can read it: `curgen.teachers` builds its registry
(``REGISTRY``, ``HANDED``, ``FORMS``, ``SETTINGS``, ``FIXED``) from it, `curgen.run.units` keys an experiment's
units by the modules of the teachers it runs, and the figures and the analysis, which may not import the teachers,
read the names, priors and colours here. A factory is named by a string, imported only when a teacher is built,
so that reading the catalog loads no teacher's code (torch for one).

Adding a built-in teacher is its module under ``curgen/teachers/`` with a ``make(config, planned_episodes, seed,
**kwargs)`` and one entry below (docs/engineering.md, "Adding to curgen").
"""

from __future__ import annotations

from dataclasses import dataclass, field

PRIORS: tuple[str, ...] = ("symmetry", "map", "model", "design")
"""What a teacher can be handed beyond what the protocol gives every teacher (`curgen.teachers`' docstring), in the
order a label carries them: "symmetry" the square's 8 symmetries, "map" how the rooms connect, "model" the world's
transition model or any evaluation of the student that costs no student step, "design" a curriculum designed by
hand."""


REPRESENTED: dict[str, tuple[str, ...]] = {
    "coordinates": (), "rooms": (), "geometry": (), "map": ("map",), "frame": ("symmetry",),
}
"""The representations of a target a learner of the representation study is shown
(`curgen.teachers.representation`), in the study's order, with what each encodes beyond the information protocol:
the map's door and room-path features are handed the map, the canonical frame's coordinates the symmetries."""


KINDS: tuple[str, ...] = ("paper", "ablation", "tuned", "literature", "built", "represented", "fixed")
"""What a built-in teacher is: "paper" the paper's two-stream DQN; "ablation" a variant of it in the teacher
ablation (paper.md, "Teacher ablation"); "tuned" the paper's DQN tuned like the other teachers; "literature" a
form of a teacher from the literature (paper.md, "Can other teachers do what the paper claims?"); "built" a form of
a teacher built to generalize; "represented" a learner of the representation study shown one representation of
the target (``LEARNERS``, ``REPRESENTED``); "fixed" a curriculum that does not learn. The studies pick their
teachers by it."""


@dataclass(frozen=True)
class Teacher:
    """One built-in teacher."""

    name: str
    """Its registry name: the results' ``teacher`` column, ``--teacher``'s word and the report's. A form handed
    priors is named by the teacher it is a form of followed by "+" and each prior ("tscl+symmetry+model")."""
    factory: str
    """"module:callable" of what builds it, called as ``callable(config, planned_episodes, seed, **kwargs)`` and
    imported when a teacher is first built."""
    kind: str
    """What it is, one of KINDS."""
    color: str | None = None
    """Its colour in every figure (hex RGB); None: the colour of the teacher it is a form of (``form_of``)."""
    kwargs: dict[str, object] = field(default_factory=dict)
    """Keyword arguments of ``factory``: the priors a form is handed (``symmetry=True``, ``model=True``), or the
    `curgen.config.TeacherConfig` overrides of a variant of the paper's DQN."""
    handed: tuple[str, ...] = ()
    """What its inputs encode beyond what the protocol gives every teacher, in the words and order of PRIORS; ()
    for a blind teacher."""
    form_of: str | None = None
    """The plain name of the teacher it is a form of (`curgen.teachers.FORMS`), its own name for a blind form;
    None for the paper's DQN and its variants and for the curricula that are not learned."""
    settings: str | None = None
    """The RunConfig field holding its settings (every form of a teacher reads the same one); None for a
    curriculum without settings."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"teacher {self.name!r}: kind {self.kind!r} is not one of {list(KINDS)}")
        unknown = [prior for prior in self.handed if prior not in PRIORS]
        if unknown:
            raise ValueError(f"teacher {self.name!r}: handed {unknown} are not among the priors {list(PRIORS)}")

    @property
    def module(self) -> str:
        """The dotted name of the module of its factory."""
        return self.factory.partition(":")[0]

    @property
    def plain(self) -> str:
        """The name its colour is keyed by: ``form_of``, else its own name without the priors its label carries
        ("dqn@map" of "dqn@map+map")."""
        suffix = "".join(f"+{prior}" for prior in self.handed)
        if self.form_of is None and suffix and self.name.endswith(suffix):
            return self.name[:-len(suffix)]
        return self.form_of or self.name


DQN = "curgen.teachers.stacked:make"
"""The factory of the paper's two-stream DQN teacher, called with `curgen.config.TeacherConfig` overrides."""

PAPER_TUNED: dict[str, object] = {"mask_forced": True}
"""The `curgen.config.TeacherConfig` overrides of ``paper-tuned``: the paper's DQN given the tuning budget of the
other teachers on tuning seeds (10 settings on seeds 100..104, scripts/teachers-tuning.md, "The paper's DQN"), the
setting that won there. The paper's teacher itself keeps the paper's values."""

LEARNERS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "dqn": (DQN, "teacher", ("#67000d", "#a50f15", "#ef3b2c", "#fb6a4a", "#fc9272")),
    "stages": ("curgen.teachers.stages:make", "factored", ("#49006a", "#7a0177", "#ae017e", "#dd3497", "#f768a1")),
    "pooled": ("curgen.teachers.pooled:make", "bandit", ("#7f2704", "#a63603", "#d94801", "#f16913", "#fd8d3c")),
}
"""The learners of the representation study, each shown every representation of ``REPRESENTED``: name -> (its
factory, called with ``representation=NAME``; the RunConfig field of its settings; a colour per representation, in
``REPRESENTED``'s order, darkest first). "dqn" is the paper's DQN, its task stream fed the representation
(`curgen.teachers.shown`); "stages" factored's stage models and search (`curgen.teachers.stages`); "pooled" the
curriculum bandit's model pooled over targets with the representation as covariates (`curgen.teachers.pooled`)."""


KEPT: dict[str, dict[str, object]] = {
    "dqn@coordinates": {"mask_forced": True}, "dqn@rooms": {"mask_forced": True},
    "dqn@geometry": {"mask_forced": True, "time_aware": True}, "dqn@map+map": {"mask_forced": True, "time_aware": True},
    "dqn@frame+symmetry": {"mask_forced": True},
    "stages@coordinates": {}, "stages@rooms": {}, "stages@geometry": {"prior_precision": 10.0},
    "stages@map+map": {"prior_precision": 10.0}, "stages@frame+symmetry": {"prior_precision": 10.0},
    "pooled@coordinates": {"prior_precision": 10.0}, "pooled@rooms": {}, "pooled@geometry": {"prior_precision": 10.0},
    "pooled@map+map": {}, "pooled@frame+symmetry": {"prior_precision": 10.0},
}
"""Each representation-study teacher's kept setting, as overrides of its learner's config: of the three settings
its learner tries (scripts/representation_tuning.py, docs/preregistration.md), the one of lowest zero-shot ratio on
tuning seeds 100..102 with the pair TR>BL held out (every setting's runs: results/representation-tuning.csv.gz)."""


def represented_name(learner: str, representation: str) -> str:
    """The registry name of ``learner`` shown ``representation``: "learner@representation", then what the
    representation is handed ("dqn@frame+symmetry")."""
    return f"{learner}@{representation}" + "".join(f"+{prior}" for prior in REPRESENTED[representation])


TEACHERS: tuple[Teacher, ...] = (
    Teacher("paper", DQN, "paper", "#d62728", settings="teacher"),
    # "goal-blind" zeroes the task stream's input: if it does as well, the goal encoding is not what generalises.
    Teacher("mask-forced", DQN, "ablation", "#ff7f0e", {"mask_forced": True}, settings="teacher"),
    Teacher("time-aware", DQN, "ablation", "#000075", {"time_aware": True}, settings="teacher"),
    Teacher("mask-forced+time-aware", DQN, "ablation", "#469990", {"mask_forced": True, "time_aware": True},
            settings="teacher"),
    Teacher("slow-exploration", DQN, "ablation", "#f032e6", {"exploration_steps": 3000}, settings="teacher"),
    Teacher("learning-starts-1000", DQN, "ablation", "#808000", {"learning_starts": 1000}, settings="teacher"),
    Teacher("goal-blind", DQN, "ablation", "#9a6324", {"goal_blind": True}, settings="teacher"),
    Teacher("paper-tuned", DQN, "tuned", "#8c564b", PAPER_TUNED, settings="teacher"),
    # Each teacher from the literature: its blind form, then its form with priors.
    Teacher("tscl", "curgen.teachers.tscl:make", "literature", "#1f77b4", form_of="tscl", settings="tscl"),
    Teacher("tscl+symmetry+model", "curgen.teachers.tscl:make", "literature",
            kwargs={"symmetry": True, "model": True}, handed=("symmetry", "model"), form_of="tscl", settings="tscl"),
    Teacher("curriculum-bandit", "curgen.teachers.bandit:make", "literature", "#9467bd",
            form_of="curriculum-bandit", settings="bandit"),
    Teacher("curriculum-bandit+symmetry", "curgen.teachers.bandit:make", "literature",
            kwargs={"symmetry": True}, handed=("symmetry",), form_of="curriculum-bandit", settings="bandit"),
    Teacher("retrieval", "curgen.teachers.retrieval:make", "literature", "#bcbd22",
            form_of="retrieval", settings="retrieval"),
    Teacher("retrieval+symmetry", "curgen.teachers.retrieval:make", "literature",
            kwargs={"symmetry": True}, handed=("symmetry",), form_of="retrieval", settings="retrieval"),
    Teacher("dqn-mc", "curgen.teachers.dqn_mc:make", "literature", "#17becf", form_of="dqn-mc", settings="dqn_mc"),
    Teacher("dqn-mc+symmetry", "curgen.teachers.dqn_mc:make", "literature",
            kwargs={"symmetry": True}, handed=("symmetry",), form_of="dqn-mc", settings="dqn_mc"),
    # Its features encode the symmetries and the map by construction, so its one form carries both.
    Teacher("factored+symmetry+map", "curgen.teachers.factored:make", "built", "#e377c2",
            handed=("symmetry", "map"), form_of="factored", settings="factored"),
    # Each learner of the representation study shown each representation: a teacher of its own.
    *(Teacher(represented_name(learner, shown), factory, "represented", colors[i],
              {"representation": shown, **KEPT[represented_name(learner, shown)]}, handed=REPRESENTED[shown],
              settings=settings)
      for learner, (factory, settings, colors) in LEARNERS.items() for i, shown in enumerate(REPRESENTED)),
    Teacher("natural", "curgen.teachers.fixed:natural", "fixed", "#2ca02c", handed=("design",)),
    Teacher("random", "curgen.teachers.fixed:uniform", "fixed", "#7f7f7f"),
)
"""Every built-in teacher, in the order the report lists them, by kind (KINDS): the paper's DQN, its ablation's
variants and its tuned variant, the teachers from the literature, the teacher built to generalize, the curricula
that are not learned."""

BY_NAME: dict[str, Teacher] = {teacher.name: teacher for teacher in TEACHERS}
"""Built-in teacher name -> its entry."""

COLORS: dict[str, str] = {teacher.plain: teacher.color for teacher in TEACHERS if teacher.color is not None}
"""Plain teacher name (a form's ``form_of``, else its name) -> its colour: a teacher's forms share one."""
