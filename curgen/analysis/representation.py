"""The representation study judged (docs/preregistration.md): each teacher's ratio to target-only zero-shot and in
interpolation, its paired comparison with the natural curriculum, and every preregistered hypothesis and mark by the
interval rule (`stats.verdict`: "holds" where the interval lies wholly below 1, "does not hold" where it lies at or
above 1, "inconclusive" otherwise).

Rows are representation.csv's (`curgen.results.SCHEMAS["representation"]`): zero-shot one per run summing its test
tasks (phase 'zero-shot') and one per task of the search's sample (phase 'sampled'), interpolation one per window of
500 episodes, of which the last is the one measured. The learners and
representations are the catalog's (`curgen.catalog.LEARNERS`, `REPRESENTED`), so this module reads no teacher code.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from curgen import catalog
from curgen.analysis import limits
from curgen.analysis.selection import measured, paired_comparison, paired_ratio, summed_comparison, summed_ratio
from curgen.analysis.stats import Comparison, Interval, as_mark, described, verdict

TESTS = ("zero-shot", "interpolation")
"""The study's two tests, as its rows' ``experiment``."""
BLIND = tuple(name for name, handed in catalog.REPRESENTED.items() if not handed)
"""The representations handed nothing beyond the protocol."""
WITH_PRIORS = tuple(name for name, handed in catalog.REPRESENTED.items() if handed)
"""The representations handed the map or the symmetries."""
HEADLINE = ("paper", "paper-tuned", "curriculum-bandit+symmetry", "factored+symmetry+map", "natural")
"""The headline's curricula, rerun by the study on its seeds."""
ORIGINAL = {"paper": ("zero-shot", "paper"), "paper-tuned": ("teachers", "paper-tuned"),
            "curriculum-bandit+symmetry": ("teachers", "curriculum-bandit+symmetry"),
            "factored+symmetry+map": ("teachers", "factored+symmetry+map"), "natural": ("zero-shot", "natural")}
"""Where each headline curriculum's original zero-shot rows are: (experiment, teacher), the headline's seeds."""
SHARE_MARK = 0.80
"""The third mark: the share of the per-task limit's saving on the unseen pair a teacher is to reach."""


def name(learner: str, representation: str) -> str:
    """The teacher of ``learner`` shown ``representation``."""
    return catalog.represented_name(learner, representation)


def taken_rows(rows: pd.DataFrame, test: str) -> pd.DataFrame:
    """The summed rows a test's ratio is taken on (`selection.summed_ratio`), one per seed and teacher: zero-shot's
    sum over every test task, interpolation's last window."""
    part = rows[(rows["experiment"] == test).to_numpy()]
    if test == "interpolation":
        return part[(part["episode"] == part["episode"].max()).to_numpy()]
    return part[(part["phase"] == "zero-shot").to_numpy()]


def sampled_rows(rows: pd.DataFrame) -> pd.DataFrame:
    """Zero-shot's rows on the search's sample of the test tasks, one per task: what a share of the search's
    limits is taken on."""
    return rows[((rows["experiment"] == "zero-shot") & (rows["phase"] == "sampled")).to_numpy()]


def ratio(rows: pd.DataFrame, teacher: str, test: str) -> Interval:
    """``teacher``'s cost over its paired target-only cost in ``test``, 95% CI over its seeds."""
    part = taken_rows(rows, test)
    return summed_ratio(part[(part["teacher"] == teacher).to_numpy()])


def versus(rows: pd.DataFrame, teacher: str, other: str, test: str) -> Comparison:
    """``teacher`` against ``other`` in ``test``, on the same seeds and targets."""
    part = taken_rows(rows, test)
    return summed_comparison(part[(part["teacher"] == teacher).to_numpy()], part[(part["teacher"] == other).to_numpy()])


@dataclass(frozen=True)
class Judged:
    """One preregistered hypothesis or mark and what the seeds say of it."""

    label: str
    claim: str
    outcome: str
    """'supported', 'refuted' or 'inconclusive' (a hypothesis); 'met', 'missed' or 'inconclusive' (a mark)."""
    evidence: str
    """The intervals it rests on, in words."""


def _text(interval: Interval) -> str:
    return f"{interval.estimate:.3f} [{interval.low:.3f}, {interval.high:.3f}]"


def _all(verdicts: list[str], wanted: str, against: str) -> str:
    """'supported' if every verdict is ``wanted``, 'refuted' if any is ``against``, else 'inconclusive'."""
    if all(v == wanted for v in verdicts):
        return "supported"
    return "refuted" if against in verdicts else "inconclusive"


def judged(rows: pd.DataFrame, original: dict[str, pd.DataFrame], search: pd.DataFrame | None) -> list[Judged]:
    """Every hypothesis (H1..H6) and mark of the preregistration, in its order. ``original``: experiment ->
    its rows (zero-shot.csv and teachers.csv: the headline curricula on their original seeds); ``search``:
    search.csv's rows, or None (the third mark then reads 'inconclusive', no limit to hold it against)."""
    learners = tuple(catalog.LEARNERS)
    zero = {t: ratio(rows, t, "zero-shot") for t in rows["teacher"].unique()}
    out = []
    blind = [name(lr, r) for lr in learners for r in BLIND]
    words = [verdict(zero[t]) for t in blind]
    outcome = "refuted" if "holds" in words else "supported"
    best_blind = min(blind, key=lambda t: zero[t].estimate)
    out.append(Judged("H1", "with a blind representation no learner is cheaper than target-only zero-shot", outcome,
                      f"{sum(w == 'holds' for w in words)} of {len(blind)} blind teachers cheaper; the lowest, "
                      f"{best_blind}, {_text(zero[best_blind])}"))
    priors = [name(lr, r) for lr in learners for r in WITH_PRIORS]
    words = [verdict(zero[t]) for t in priors]
    out.append(Judged("H2", "with the map or the frame every learner is cheaper than target-only zero-shot",
                      _all(words, "holds", "does not hold"),
                      f"{sum(w == 'holds' for w in words)} of {len(priors)} cheaper; "
                      + "; ".join(f"{t} {_text(zero[t])}" for t in priors)))
    shown = [name("dqn", r) for r in WITH_PRIORS]
    against = {t: versus(rows, t, "natural", "zero-shot") for t in shown}
    words = [verdict(c.ratio) for c in against.values()]
    outcome = "supported" if "holds" in words else ("refuted" if all(w == "does not hold" for w in words)
                                                   else "inconclusive")
    out.append(Judged("H3", "the paper's DQN shown the map or the frame is cheaper than the natural curriculum "
                      "zero-shot", outcome, "; ".join(f"{t} / natural {_text(c.ratio)}, cheaper on {c.cheaper} of "
                                                      f"{c.seeds} seeds" for t, c in against.items())))
    agree = [r for r in catalog.REPRESENTED if len({verdict(zero[name(lr, r)]) for lr in learners}) == 1]
    out.append(Judged("H4", "within each representation the three learners reach the same verdict zero-shot",
                      "supported" if len(agree) == len(catalog.REPRESENTED) else "refuted",
                      f"they agree on {len(agree)} of {len(catalog.REPRESENTED)} representations"
                      + (f" ({', '.join(agree)})" if agree else "")))
    pairs = [(name(lr, r), name(lr, "map")) for lr in learners for r in BLIND]
    found = [(a, versus(rows, a, b, "interpolation")) for a, b in pairs]
    cheaper = [a for a, c in found if verdict(c.ratio) == "holds"]
    out.append(Judged("H5", "in interpolation no learner is cheaper with a blind representation than with the map",
                      "refuted" if cheaper else "supported",
                      f"{len(cheaper)} of {len(found)} blind teachers cheaper than their learner with the map"
                      + (f": {', '.join(cheaper)}" if cheaper else "")))
    same, lines = [], []
    for teacher in HEADLINE:
        experiment, label = ORIGINAL[teacher]
        then = measured(original[experiment], "zero-shot")
        then = then[((then["teacher"] == label) & (then["reading"] == "goal-reward")).to_numpy()]
        original_ratio = paired_ratio(then)
        before, now = verdict(original_ratio), verdict(zero[teacher])
        same.append(before == now)
        lines.append(f"{teacher} {_text(zero[teacher])}: {now} (was {_text(original_ratio)}: {before})")
    # And the built teacher against the natural curriculum, on the teachers study's seeds then and these now.
    then = measured(original["teachers"], "zero-shot")
    then = then[(then["reading"] == "goal-reward").to_numpy()]
    built = "factored+symmetry+map"
    original_against = paired_comparison(then[(then["teacher"] == built).to_numpy()],
                                         then[(then["teacher"] == "natural").to_numpy()]).ratio
    before = verdict(original_against)
    now_against = versus(rows, built, "natural", "zero-shot")
    same.append(verdict(now_against.ratio) == before)
    lines.append(f"{built} / natural {_text(now_against.ratio)}: {verdict(now_against.ratio)} "
                 f"(was {_text(original_against)}: {before})")
    out.append(Judged("H6", "the headline's curricula reach their original zero-shot verdicts on fresh seeds, and "
                      "`factored+symmetry+map` against natural",
                      "supported" if all(same) else "refuted", "; ".join(lines)))
    out.append(Judged("mark 1", "a blind teacher cheaper than target-only zero-shot",
                      as_mark(verdict(zero[best_blind])), f"{best_blind} {_text(zero[best_blind])}"))
    best = min(against, key=lambda t: against[t].ratio.estimate)
    out.append(Judged("mark 2", "the paper's DQN with the best representation below the natural curriculum "
                      "zero-shot", as_mark(verdict(against[best].ratio)),
                      f"{best} / natural {_text(against[best].ratio)}"))
    out.append(share_mark(rows, search))
    return out


def share_mark(rows: pd.DataFrame, search: pd.DataFrame | None) -> Judged:
    """The third mark: the teacher with priors of highest share of the per-task limit's saving on the unseen pair
    (`limits.judge`, on the limit's sampled test tasks), its interval against SHARE_MARK."""
    claim = f"a teacher with priors at {SHARE_MARK:.0%} of the per-task attainable saving on the unseen pair"
    if search is None or not (search["reading"] == "goal-reward").any():
        return Judged("mark 3", claim, "inconclusive", "no search study to hold it against")
    part = sampled_rows(rows)
    handed = {t.name: t.handed for t in catalog.TEACHERS}
    candidates = [t for t in part["teacher"].unique() if handed.get(t) and t != "natural"]
    judged_ = {t: limits.judge(part[(part["teacher"] == t).to_numpy()], search, "goal-reward", "test")
               for t in candidates}
    best = max(judged_, key=lambda t: judged_[t].share.estimate)
    share = judged_[best].share
    outcome = described("met" if share.low >= SHARE_MARK else ("missed" if share.high < SHARE_MARK else "inconclusive"),
                        share.seeds)
    return Judged("mark 3", claim, outcome, f"{best}: {share.estimate:.0%} [{share.low:.0%}, {share.high:.0%}] of "
                  f"the saving; ratio {_text(judged_[best].ratio)} on {judged_[best].tasks} tasks, limit "
                  f"{_text(judged_[best].limit)}")
