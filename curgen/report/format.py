"""How the report writes its numbers: intervals, crossing episodes and lists of curricula as markdown cell text.
Every table of paper.md, and `--compare`'s, formats through these, so one number reads the same everywhere."""

from __future__ import annotations

import numpy as np
import pandas as pd

from curgen.analysis.limits import Judgement
from curgen.analysis.stats import Crossing, Interval


def ci(interval: Interval, digits: int = 0) -> str:
    """'estimate [low, high]' with thousands separators and ``digits`` decimals; 'nan' bounds with one seed."""
    return f"{interval.estimate:,.{digits}f} [{interval.low:,.{digits}f}, {interval.high:,.{digits}f}]"


def estimate_ci(interval: Interval, digits: int = 3) -> str:
    """`ci`, or the estimate alone where the interval is unknown (one seed): the search study's cells."""
    estimate, low, high = interval
    if np.isnan(low):
        return f"{estimate:,.{digits}f}"
    return f"{estimate:,.{digits}f} [{low:,.{digits}f}, {high:,.{digits}f}]"


def crossing_text(c: Crossing) -> str:
    """'episode [low, high]', 'never', and the share of resamples that never cross where some do not."""
    text = "never" if c.episode is None else f"{c.episode}"
    if not np.isnan(c.low):
        text += f" [{c.low:.0f}, {c.high:.0f}]"
    if c.never > 0:
        text += f" (no crossing in {c.never:.0%} of resamples)"
    return text


def curricula_text(shares: pd.Series) -> str:
    """Curricula and their shares (a Series, curriculum -> share in [0, 1], in the order to list them) as
    '`S(TL>TR) D T` (40%); `T` (20%)'."""
    return "; ".join(f"`{c}` ({v:.0%})" for c, v in shares.items())


def share_text(judgement: Judgement) -> str:
    """A curriculum's share of the attainable saving (`curgen.analysis.limits.judge`) as a cell: '62% [55%, 70%]'
    (the estimate alone with one seed); where the curriculum is cheaper than the limit, 'beyond' and the two
    ratios, 'beyond: 0.601 vs limit 0.614' (a share above 100% would only say the limit is not one); where the
    limit's interval reaches 1, 'no saving' (there is nothing to share)."""
    if judgement.status == "no saving":
        return "no saving"
    if judgement.status == "beyond":
        return f"beyond: {judgement.ratio.estimate:.3f} vs limit {judgement.limit.estimate:.3f}"
    estimate, low, high = judgement.share
    if np.isnan(low):
        return f"{estimate:.0%}"
    return f"{estimate:.0%} [{low:.0%}, {high:.0%}]"
