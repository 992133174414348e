"""How the report writes its numbers: intervals, crossing episodes and lists of curricula as markdown cell text.
Every table of paper.md, and `--compare`'s, formats through these, so one number reads the same everywhere."""

from __future__ import annotations

import numpy as np
import pandas as pd

from curgen.analysis.limits import MIN_SAVING, Judgement
from curgen.analysis.selection import learns
from curgen.analysis.stats import Comparison, Crossing, Interval, cheaper


def ci(interval: Interval, digits: int = 0) -> str:
    """'estimate [low, high]' with thousands separators and ``digits`` decimals; 'nan' bounds with one seed."""
    return f"{interval.estimate:,.{digits}f} [{interval.low:,.{digits}f}, {interval.high:,.{digits}f}]"


def comparison_text(found: Comparison | None) -> str:
    """Two curricula on the same seeds (`curgen.analysis.stats.comparison`) as a cell: 'ratio [low, high], k of n
    seeds: word', the word by the interval rule (`stats.cheaper`); '-' where there is no comparison."""
    if found is None:
        return "-"
    return f"{ci(found.ratio, digits=3)}, {found.cheaper} of {found.seeds} seeds: {cheaper(found.ratio)}"


def estimate_ci(interval: Interval, digits: int = 3) -> str:
    """`ci`, or the estimate alone where the interval is unknown (one seed): the search study's cells."""
    estimate, low, high = interval
    if np.isnan(low):
        return f"{estimate:,.{digits}f}"
    return f"{estimate:,.{digits}f} [{low:,.{digits}f}, {high:,.{digits}f}]"


def resample_share(share: float) -> str:
    """A share of resamples in [0, 1] as a whole percentage that never rounds to 0% or 100% when it is not
    either: '<1%', '>99%'."""
    text = f"{share:.0%}"
    if text == "0%" and share > 0:
        return "<1%"
    if text == "100%" and share < 1:
        return ">99%"
    return text


def crossing_text(c: Crossing, origin: int = 0) -> str:
    """'episode [low, high]', and '(no crossing in 12% of resamples)' where some resamples never cross; for a
    curve that never crosses, 'never (in 98% of resamples)' and no interval: the interval is of the resamples
    that do cross, so beside "never" it would read as one. Episodes count from ``origin``, the first episode of
    the rows the crossing is measured on (extrapolation's test phase), so 0 is the first episode measured."""
    if c.episode is None:
        return f"never (in {resample_share(c.never)} of resamples)"
    text = f"{c.episode - origin}"
    if not np.isnan(c.low):
        text += f" [{c.low - origin:.0f}, {c.high - origin:.0f}]"
    if c.never > 0:
        text += f" (no crossing in {resample_share(c.never)} of resamples)"
    return text


def crossing_cell(c: Crossing | None, measured: pd.DataFrame) -> str:
    """A crossing column's cell for one curriculum, whose crossing ``c`` was taken on the rows ``measured``
    (`curgen.analysis.selection.measured` of its run): `crossing_text` counted from their first episode; '-' for a
    frozen run (``c`` None) and for a curriculum that does not learn (`selection.learns`), whose cost has no
    learning curve: its crossing would only say from when two noisy moving averages stay apart, and its verdict
    asks none (`selection.verdict_limit`)."""
    if c is None or not learns(measured):
        return "-"
    return crossing_text(c, int(measured["episode"].min()))


CROSSING_HEADER = "crossing episode [95% CI] (extrapolation: episode of the test phase, 0 its first)"
"""The header of a crossing column whose rows include extrapolation's, counted from its test phase's first
episode (`crossing_cell`)."""


def curricula_text(shares: pd.Series) -> str:
    """Curricula and their shares (a Series, curriculum -> share in [0, 1], in the order to list them) as
    '`S(TL>TR) D T` (40%); `T` (20%)'."""
    return "; ".join(f"`{c}` ({v:.0%})" for c, v in shares.items())


def share_text(judgement: Judgement) -> str:
    """A curriculum's share of the attainable saving (`curgen.analysis.limits.judge`) as a cell: '62% [55%, 70%]'
    (the estimate alone with one seed); where the curriculum is cheaper than the limit, 'beyond' and the two
    ratios, 'beyond: 0.601 vs limit 0.614' (a share above 100% would only say the limit is not one); where the
    limit's interval reaches 1, 'no saving' (there is nothing to share); where the limit saves less than
    `limits.MIN_SAVING` of target-only's cost, 'under 5% to save' and the limit's ratio."""
    if judgement.status == "no saving":
        return "no saving"
    if judgement.status == "little":
        return f"under {MIN_SAVING:.0%} to save: limit {judgement.limit.estimate:.3f}"
    if judgement.status == "beyond":
        return f"beyond: {judgement.ratio.estimate:.3f} vs limit {judgement.limit.estimate:.3f}"
    estimate, low, high = judgement.share
    if np.isnan(low):
        return f"{estimate:.0%}"
    return f"{estimate:.0%} [{low:.0%}, {high:.0%}]"
