"""Confidence intervals over seeds, and the one verdict rule of paper.md: statistics on arrays, per-seed values
in and (estimate, interval) out. Which rows of the results the values come from is `curgen.analysis.selection`'s.

One bootstrap serves every interval (a mean, a ratio of means, a ratio of ratios, the crossing episode, the
figures' bands): resampling whole seeds, never pooled episodes, and taking the resampled statistics' quantiles at
`interval_levels`, Hesterberg's expanded percentile levels for the number of seeds. A seed is the unit of
replication: episodes within a seed share one teacher and are not independent. `resample_seeds` draws the
resamples, the same ones for a given number of seeds and resamples, so every interval of a report is reproducible
to the last digit.

A verdict read from an interval claims the interval's coverage, so it stands only where that coverage is measured
to be near nominal: from at least `MIN_VERDICT_SEEDS` seeds (`covering`). From fewer, a decisive word says that it
only describes the seeds it was read from (`described`).
"""

from __future__ import annotations

import hashlib
import math
from collections import OrderedDict
from typing import NamedTuple

import numba
import numpy as np
import scipy.special
import scipy.stats

N_RESAMPLES = 10_000
"""Resamples behind a mean's or a ratio's interval."""
CURVE_RESAMPLES = 2_000
"""Resamples behind a crossing episode's interval and a figure's band: each resample recomputes a whole curve."""
CI_SEED = 20200101
"""Seed of every resampling, so a report's intervals are reproducible to the last digit."""
LEVEL = 0.95
"""Confidence level of every interval."""
COVERAGE_REQUIRED = 0.93
"""The least coverage an interval must have at its number of seeds for a verdict read from it to stand: the median
over the committed cells of Appendix F's measurement (`python -m curgen.report coverage`, from
scripts/interval_coverage.py), against a nominal LEVEL."""
MIN_VERDICT_SEEDS = 10
"""The fewest seeds whose interval reaches COVERAGE_REQUIRED in that measurement: the expanded percentile interval
covers a median 94.3% with 10 seeds, 89.5% with 5 and 71.9% with 3, and no count between 5 and 10 was measured
(tests/test_coverage.py holds this constant to results/interval-coverage.csv.gz)."""
SMOOTHING = 50
"""Episodes of the trailing moving average behind the learning curves and every crossing episode."""
LAST = 500
"""The ratio of a curriculum's cost to the paired baseline's is taken over the last this many episodes of a run
that learns."""


class _Seeded:
    """What `Interval` and `Crossing` add to their tuple: ``seeds``, the number of seeds resampled, which a verdict
    needs to know whether the interval covers (`covering`). It rides beside the tuple, not in it, so the tuple
    unpacks and compares as its numbers alone; None where it is not known (one written by hand), which a verdict
    refuses."""

    seeds: int | None = None

    def _replace(self, **changes):
        seeds = changes.pop("seeds", self.seeds)
        return type(self)(*super()._replace(**changes), seeds=seeds)

    def __repr__(self) -> str:
        return f"{super().__repr__()[:-1]}, seeds={self.seeds!r})"


class _Bounds(NamedTuple):
    estimate: float
    low: float
    high: float


class Interval(_Seeded, _Bounds):
    """An estimate and its bootstrap interval over seeds (low, high), both NaN with a single seed; and beside
    them its ``seeds`` (`_Seeded`): it unpacks as (estimate, low, high)."""

    def __new__(cls, estimate: float, low: float, high: float, seeds: int | None = None) -> Interval:
        self = super().__new__(cls, estimate, low, high)
        self.seeds = seeds
        return self


def resample_seeds(n_seeds: int, n_resamples: int, seed: int = CI_SEED) -> np.ndarray:
    """Indices of ``n_resamples`` bootstrap resamples of ``n_seeds`` seeds, int64 (n_resamples, n_seeds): each
    row draws n_seeds seeds uniformly with replacement."""
    if n_seeds < 1:
        raise ValueError("a bootstrap needs at least one seed")
    return np.random.default_rng(seed).integers(0, n_seeds, size=(n_resamples, n_seeds))


def interval_levels(n_seeds: int, level: float = LEVEL) -> tuple[float, float]:
    """The quantile levels (low, high) at which every interval over ``n_seeds`` >= 2 seeds is taken from its
    resampled statistics: the expanded percentile interval's (`expanded_levels`). The plain percentile levels,
    (1 -+ level)/2, cover a median 90.1% with 10 seeds and 81.2% with 5 (Appendix F); these 94.3% and 89.5%."""
    return expanded_levels(n_seeds, level)


def percentile_interval(resampled, n_seeds: int, level: float = LEVEL) -> tuple[float, float]:
    """(low, high): the quantiles at `interval_levels` of statistics resampled from ``n_seeds`` seeds."""
    low, high = np.quantile(resampled, interval_levels(n_seeds, level))
    return float(low), float(high)


def bootstrap_ci(values, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED,
                 statistic=np.mean) -> Interval:
    """``statistic`` of per-seed ``values`` (shape (n_seeds,), or (n_seeds, k) for a statistic over axis 0
    returning one number, e.g. a ratio of two means) and its bootstrap interval over seeds (`percentile_interval`,
    at the expanded levels), which knows its number of seeds. The statistics of column means (`np.mean`,
    `ratio_of_means`, `ratio_of_ratios`) are computed for all resamples at once (`resampled_column_means`), bit for
    bit what the loop over resamples gives; any other runs that loop."""
    values = np.asarray(values, dtype=np.float64)
    estimate, resampled = _resampled(values, statistic, n_resamples, seed, "bootstrap_ci")
    n_seeds = values.shape[0]
    if resampled is None:
        return Interval(estimate, float("nan"), float("nan"), n_seeds)
    return Interval(estimate, *percentile_interval(resampled, n_seeds, level), n_seeds)


def _resampled(values: np.ndarray, statistic, n_resamples: int, seed: int, caller: str
               ) -> tuple[float, np.ndarray | None]:
    """``statistic`` of ``values`` and of each of its `resample_seeds` resamples (None with a single seed), the
    statistics of column means computed for all resamples at once."""
    if values.shape[0] < 1:
        raise ValueError(f"{caller} needs at least one seed")
    estimate = float(statistic(values))
    if values.shape[0] == 1:
        return estimate, None
    picks = resample_seeds(values.shape[0], n_resamples, seed)
    of_means = _OF_COLUMN_MEANS.get(statistic)
    # np.mean of a 2-D resample is the mean of all its entries, not of its columns: that case takes the loop.
    if of_means is not None and (values.ndim == 2) == (statistic is not np.mean):
        return estimate, of_means(resampled_column_means(values, picks))
    return estimate, np.array([statistic(values[p]) for p in picks])


def resampled_column_means(values: np.ndarray, picks: np.ndarray) -> np.ndarray:
    """Mean over each resample's seeds, float64 (n_resamples,) for values (n_seeds,), (n_resamples, k) for
    (n_seeds, k); picks: `resample_seeds`'s indices. Each resample's column is laid out contiguously before it
    is reduced, so numpy sums it in the order it sums ``values[p][:, j]`` alone (tests/test_stats.py)."""
    if values.ndim == 1:
        return values[picks].mean(axis=1)
    return np.ascontiguousarray(values[picks].transpose(0, 2, 1)).mean(axis=2)


def bootstrap_means(values, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> Interval:
    """`bootstrap_ci` of the mean of per-seed ``values`` (n_seeds,), or of the ratio of the two columns' means
    (`ratio_of_means`) for (n_seeds, 2)."""
    values = np.asarray(values, dtype=np.float64)
    return bootstrap_ci(values, level, n_resamples, seed, ratio_of_means if values.ndim == 2 else np.mean)


def ratio_of_means(pairs: np.ndarray) -> float:
    """mean(column 0) / mean(column 1) of an (n_seeds, 2) array: a ratio whose interval resamples seeds."""
    return float(pairs[:, 0].mean() / pairs[:, 1].mean())


def ratio_interval(pairs, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> Interval:
    """`bootstrap_ci` of `ratio_of_means` of per-seed (cost, baseline) pairs (n_seeds, 2): mean cost over mean
    baseline and its bootstrap interval resampling seeds, the pair of a seed kept together."""
    return bootstrap_ci(pairs, level, n_resamples, seed, statistic=ratio_of_means)


def ratio_of_ratios(quads: np.ndarray) -> float:
    """(mean column 0 / mean column 1) / (mean column 2 / mean column 3) of an (n_seeds, 4) array: one ratio of
    means over another, measured on the same seeds."""
    return float((quads[:, 0].mean() / quads[:, 1].mean()) / (quads[:, 2].mean() / quads[:, 3].mean()))


class Comparison(NamedTuple):
    """Two curricula on the same seeds and tasks (`comparison`)."""

    ratio: Interval
    """The first's ratio to target-only over the second's, and its interval resampling seeds."""
    cheaper: int
    """Seeds on which the first's ratio is the lower."""
    seeds: int
    """Seeds compared."""


def comparison(quads) -> Comparison:
    """Two curricula compared on the same seeds, from per-seed means (n_seeds, 4): the first's cost and paired
    target-only cost, then the second's. `ratio_of_ratios` with its bootstrap over seeds (a seed's four means
    kept together), and on how many seeds the first is the cheaper relative to its target-only cost."""
    quads = np.asarray(quads, dtype=np.float64)
    cheaper = int((quads[:, 0] / quads[:, 1] < quads[:, 2] / quads[:, 3]).sum())
    return Comparison(bootstrap_ci(quads, statistic=ratio_of_ratios), cheaper, len(quads))


_OF_COLUMN_MEANS = {
    np.mean: lambda means: means,
    ratio_of_means: lambda means: means[:, 0] / means[:, 1],
    ratio_of_ratios: lambda means: (means[:, 0] / means[:, 1]) / (means[:, 2] / means[:, 3]),
}
"""Statistics that are a function of the column means -> that function applied to resampled means (R, k)."""


def moving_average(values, window: int) -> np.ndarray:
    """Trailing moving average, float64 (..., n), of ``values`` (..., n) along its last axis: entry i is the mean
    of ``values[..., max(0, i - window + 1) : i + 1]``, the last ``window`` points up to and including i. The
    first ``window - 1`` entries average what exists so far (entry 0 is values[..., 0] itself), so the output
    has the input's length and never looks ahead. Each row is computed as it would be alone."""
    values = np.asarray(values, dtype=np.float64)
    if values.ndim < 1:
        raise ValueError("moving_average takes an array of at least one axis, got a scalar")
    if window < 1:
        raise ValueError(f"window {window} must be at least 1")
    zeros = np.zeros((*values.shape[:-1], 1))
    sums = np.cumsum(np.concatenate((zeros, values), axis=-1), axis=-1)
    ends = np.arange(1, values.shape[-1] + 1)
    starts = np.maximum(0, ends - window)
    return (sums[..., ends] - sums[..., starts]) / (ends - starts)


def first_stays_below(a: np.ndarray, b: np.ndarray) -> int | None:
    """Index of the first point from which a < b holds at every later point; None if a >= b at the end."""
    index = stays_below_from(np.asarray(a)[None], np.asarray(b)[None])[0]
    return None if index < 0 else int(index)


def stays_below_from(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """`first_stays_below` of every row of a, b (m, n): int64 (m,), -1 where a row never stays below."""
    below = a < b
    last_not_below = below.shape[1] - 1 - np.argmax(~below[:, ::-1], axis=1)
    index = np.where(below.all(axis=1), 0, last_not_below + 1)
    return np.where(below[:, -1], index, -1)


class _CrossingFields(NamedTuple):
    episode: int | None
    """First episode from which the seed-mean curve stays below to the end of the run; None if it never does."""
    low: float
    high: float
    """Bootstrap interval of the episode over the resamples in which it crosses, at `interval_levels` (NaN if none
    do, or with a single seed)."""
    never: float
    """Share of resamples in which it never stays below."""


class Crossing(_Seeded, _CrossingFields):
    """When a curriculum's smoothed cost drops below target-only's for good: (episode, low, high, never), and
    beside them its ``seeds`` (`_Seeded`)."""

    def __new__(cls, episode: int | None, low: float, high: float, never: float, seeds: int | None = None
                ) -> Crossing:
        self = super().__new__(cls, episode, low, high, never)
        self.seeds = seeds
        return self


_CROSSINGS: OrderedDict[bytes, Crossing] = OrderedDict()
"""Digest of a crossing's inputs -> the crossing, most recently used last: the report asks for one run's crossing
from several tables, and each costs a 2,000-resample bootstrap of whole curves."""
_CROSSINGS_KEPT = 512


def _digest(*parts) -> bytes:
    """A digest of arrays (their dtype, shape and bytes) and scalars, equal exactly when the inputs are."""
    h = hashlib.blake2b(digest_size=20)
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(f"{part.dtype.str}{part.shape}".encode())
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(repr(part).encode())
        h.update(b"|")
    return h.digest()


def crossing(cost: np.ndarray, baseline: np.ndarray, episodes: np.ndarray, window: int = SMOOTHING,
             n_resamples: int = CURVE_RESAMPLES, level: float = LEVEL) -> Crossing:
    """The episode from which the seed-mean trailing moving average (``window``) of ``cost`` stays below that of
    ``baseline`` to the end, with its bootstrap over seeds. cost, baseline: float (n_seeds, n_episodes), one row
    per seed; episodes: (n_episodes,), the episode numbers the columns stand for. A pure function of its inputs,
    so one computed before for equal inputs is returned again (`_CROSSINGS`)."""
    cost, baseline, episodes = np.asarray(cost), np.asarray(baseline), np.asarray(episodes)
    key = _digest(cost, baseline, episodes, window, n_resamples, level)
    if key not in _CROSSINGS:
        _CROSSINGS[key] = _crossing(cost, baseline, episodes, window, n_resamples, level)
        while len(_CROSSINGS) > _CROSSINGS_KEPT:
            _CROSSINGS.popitem(last=False)
    _CROSSINGS.move_to_end(key)
    return _CROSSINGS[key]


def _crossing(cost: np.ndarray, baseline: np.ndarray, episodes: np.ndarray, window: int, n_resamples: int,
              level: float) -> Crossing:
    """`crossing`, computed: the resamples' crossings by `_resampled_crossings`, the kernel of
    `resampled_crossings_reference`."""
    i = stays_below_from(moving_average(cost.mean(0)[None], window), moving_average(baseline.mean(0)[None], window))
    point = int(np.where(i < 0, -1, episodes[np.maximum(i, 0)])[0])
    picks = resample_seeds(len(cost), n_resamples)
    found = _resampled_crossings(np.ascontiguousarray(cost, dtype=np.float64),
                                 np.ascontiguousarray(baseline, dtype=np.float64), picks, window)
    found = np.where(found < 0, -1, episodes[np.maximum(found, 0)])
    crossed = found[found >= 0].astype(np.float64)
    n_seeds = len(cost)
    low, high = percentile_interval(crossed, n_seeds, level) if len(crossed) and n_seeds > 1 else (np.nan, np.nan)
    return Crossing(None if point < 0 else point, low, high, 1.0 - len(crossed) / len(found), n_seeds)


def resampled_crossings_reference(cost: np.ndarray, baseline: np.ndarray, picks: np.ndarray, window: int
                                  ) -> np.ndarray:
    """For every resample of seeds ``picks`` (int (R, n_seeds), `resample_seeds`), the column from which the
    trailing moving average (``window``) of the resampled seed-mean ``cost`` stays below that of ``baseline`` (both
    float64 (n_seeds, n_episodes)): int64 (R,), -1 where it never does. The NumPy statement of what
    `_resampled_crossings` computes, and its test oracle: the kernel adds the same numbers in the same order."""
    return stays_below_from(moving_average(cost[picks].mean(1), window),
                            moving_average(baseline[picks].mean(1), window))


@numba.njit(cache=True)
def _resampled_crossings(cost, baseline, picks, window):  # pragma: no cover - compiled; its oracle is tested
    """`resampled_crossings_reference`, one resample at a time: NumPy's seed mean adds the resampled rows in order
    and divides by their number, and its moving average differences a running sum that starts at 0."""
    n_resamples, n_seeds = picks.shape
    n = cost.shape[1]
    found = np.empty(n_resamples, np.int64)
    c, b = np.empty(n), np.empty(n)
    c_sum, b_sum = np.zeros(n + 1), np.zeros(n + 1)
    for r in range(n_resamples):
        c[:] = cost[picks[r, 0]]
        b[:] = baseline[picks[r, 0]]
        for k in range(1, n_seeds):
            for j in range(n):
                c[j] += cost[picks[r, k], j]
                b[j] += baseline[picks[r, k], j]
        for j in range(n):
            c_sum[j + 1] = c_sum[j] + c[j] / n_seeds
            b_sum[j + 1] = b_sum[j] + b[j] / n_seeds
        last_not_below = -1
        for j in range(n):
            start = max(0, j + 1 - window)
            if not (c_sum[j + 1] - c_sum[start]) / (j + 1 - start) < (b_sum[j + 1] - b_sum[start]) / (j + 1 - start):
                last_not_below = j
        found[r] = -1 if last_not_below == n - 1 else last_not_below + 1
    return found


def covering(seeds: int | None) -> bool:
    """Whether an interval over ``seeds`` seeds covers well enough for a verdict to stand (`MIN_VERDICT_SEEDS`);
    ValueError where the number is not known."""
    if seeds is None:
        raise ValueError("an interval whose number of seeds is not known cannot be judged: its coverage depends on it")
    return seeds >= MIN_VERDICT_SEEDS


DESCRIPTIVE = "descriptive"
"""What a decisive word from too few seeds (`covering`) is marked: it describes the seeds it was read from, and
claims no coverage."""
DECISIVE = ("holds", "does not hold", "cheaper", "costlier", "met", "missed")
"""The words that claim something of the intervals; 'inconclusive' claims nothing, and stays so however wide a
covering interval would be."""


def described(word: str, seeds: int | None) -> str:
    """``word`` as a verdict over ``seeds`` seeds says it: as it is where the interval covers (`covering`) or the
    word is not decisive, else with its seeds and 'descriptive', e.g. 'holds (5 seeds: descriptive)'."""
    if word not in DECISIVE or covering(seeds):
        return word
    return f"{word} ({seeds} seeds: {DESCRIPTIVE})"


def plain(word: str) -> str:
    """A verdict's or a mark's word without what `described` adds: 'holds (5 seeds: descriptive)' -> 'holds'."""
    return word.split(" (", 1)[0]


def _carried(word: str, like: str) -> str:
    """``word`` with the qualifier `described` gave ``like`` (none if it gave none)."""
    return word + like[len(plain(like)):] if word in DECISIVE else word


def tails(cross: Crossing) -> float:
    """The share of resamples beyond each end of the crossing's interval: the lower of `interval_levels` for its
    seeds, so a crossing is judged at the level of a ratio with the same seeds (`LEVEL`'s with a single seed,
    whose interval is NaN); ValueError where the number of seeds is not known."""
    if cross.seeds is None:
        raise ValueError("a crossing whose number of seeds is not known cannot be judged: its interval depends on it")
    return interval_levels(cross.seeds)[0] if cross.seeds > 1 else (1 - LEVEL) / 2


def crossed_by(cross: Crossing, limit: int) -> bool:
    """Whether the crossing's interval says the curve stays below by episode ``limit``: it crosses, its upper end
    is at most ``limit``, and fewer than `tails` of the resamples never cross."""
    return cross.episode is not None and cross.high <= limit and cross.never < tails(cross)


def crossed_late(cross: Crossing, limit: int) -> bool:
    """Whether the crossing's interval says the curve does not stay below by episode ``limit``: at least
    1 - `tails` of the resamples never cross, or the lower end of those that do lies after ``limit``."""
    return cross.never >= 1 - tails(cross) or cross.low > limit


def verdict(ratio: Interval, cross: Crossing | None = None, limit: int | None = None) -> str:
    """The one verdict rule of paper.md, for a curriculum's cost against target-only (or one curriculum's ratio
    to another's on the same seeds): judged by the intervals, never by the point estimates. 'holds': the ratio's
    interval lies wholly below 1 and, where the claim asks a crossing by ``limit`` (of a curriculum that learns,
    `curgen.analysis.selection.verdict_limit`), the crossing's interval lies by it (`crossed_by`); 'does not
    hold': the ratio's interval lies at or above 1, or the crossing's lies after the limit (`crossed_late`);
    'inconclusive': anything else (an interval that straddles a threshold). From fewer than `MIN_VERDICT_SEEDS`
    seeds a decisive word says so (`described`)."""
    return described(_verdict(ratio, cross, limit), ratio.seeds)


def _verdict(ratio: Interval, cross: Crossing | None, limit: int | None) -> str:
    """`verdict`'s word before `described`."""
    timed = limit is not None
    if ratio.low >= 1 or (timed and cross is not None and crossed_late(cross, limit)):
        return "does not hold"
    if ratio.high < 1 and (not timed or (cross is not None and crossed_by(cross, limit))):
        return "holds"
    return "inconclusive"


def as_mark(word: str) -> str:
    """A verdict's word (`verdict`, `cheaper`) as a mark's: 'holds' and 'cheaper' met, 'does not hold' and
    'costlier' missed, anything else 'inconclusive'; a word `described` as descriptive stays so."""
    found = {"cheaper": "met", "holds": "met", "costlier": "missed", "does not hold": "missed"}.get(plain(word))
    return "inconclusive" if found is None else _carried(found, word)


def cheaper(ratio: Interval) -> str:
    """One curriculum's ratio to another's on the same seeds, judged by the interval rule: 'cheaper' where the
    interval lies wholly below 1, 'costlier' where it lies wholly above, 'inconclusive' where it reaches 1; from
    fewer than `MIN_VERDICT_SEEDS` seeds a decisive word says so (`described`)."""
    if ratio.high < 1:
        word = "cheaper"
    elif ratio.low > 1:
        word = "costlier"
    else:
        word = "inconclusive"
    return described(word, ratio.seeds)


def both(*marks: str) -> str:
    """Marks of one claim's parts combined: 'missed' where any part is missed, 'met' where every part is met,
    'inconclusive' otherwise. A descriptive part (`described`) makes the combination descriptive, unless a part
    that covers decides it alone (a missed part that covers)."""
    missed = [m for m in marks if plain(m) == "missed"]
    if missed:
        return next((m for m in missed if m == "missed"), missed[0])
    if all(plain(m) == "met" for m in marks):
        return next((m for m in marks if m != "met"), "met")
    return "inconclusive"


def mark(interval: Interval, highest: float, cross: Crossing | None = None, latest: int | None = None) -> str:
    """A mark "a ratio of at most ``highest``" (and, with ``latest``, "below target-only for good by episode
    ``latest``") judged by the interval rule: 'met' where the interval lies wholly at or below ``highest`` (and the
    crossing's interval by ``latest``, `crossed_by`), 'missed' where it lies wholly above (or the crossing's after
    ``latest``, `crossed_late`), 'inconclusive' otherwise; from fewer than `MIN_VERDICT_SEEDS` seeds a decisive
    word says so (`described`)."""
    timed = latest is not None
    if interval.low > highest or (timed and (cross is None or crossed_late(cross, latest))):
        word = "missed"
    elif interval.high <= highest and (not timed or crossed_by(cross, latest)):
        word = "met"
    else:
        word = "inconclusive"
    return described(word, interval.seeds)


# ----------------------------------------------------------------------------------------------------------------
# The intervals the report chose among, and how often each covers. With 3, 5 or 10 seeds a plain percentile
# interval runs narrow; scripts/interval_coverage.py measures by how much on the committed per-seed values, and the
# expanded percentile interval it measures is the one every interval of the report takes (`interval_levels`).

INTERVAL_METHODS = ("percentile", "bca", "expanded")
"""The intervals of a ratio of means that `ratio_intervals` computes, all from the same resamples: the plain
percentile bootstrap, the bias-corrected and accelerated one (`bca_interval`, Efron & Tibshirani 1993, 14.3) and
Hesterberg's expanded percentile (`expanded_levels`; `ratio_interval`'s)."""

_FLAT = 1e-12
"""A bootstrap distribution whose spread is at most this share of its estimate is flat (every resample the same
up to rounding): it has no bias or skew to correct, and BCa takes z0 = a = 0 there, the percentile interval."""
_SAMPLES_AT_ONCE = 100
"""Samples whose resamples `ratio_intervals` holds at once (100 x 2 means x 10,000 resamples: 16 MB)."""


def expanded_levels(n_seeds: int, level: float = LEVEL) -> tuple[float, float]:
    """The quantile levels (low, high) of Hesterberg's expanded percentile interval (The American Statistician 69,
    2015, section 4.4) for ``n_seeds`` >= 2: the percentile interval taken at Phi(-+ sqrt(n/(n-1)) t) instead of
    (1 -+ level)/2, t the (1 + level)/2 quantile of Student's t with n - 1 degrees of freedom. It widens the
    percentile interval by the factors by which the bootstrap's plug-in spread runs narrow with few seeds."""
    if n_seeds < 2:
        raise ValueError("an expanded percentile interval needs at least two seeds")
    z = math.sqrt(n_seeds / (n_seeds - 1)) * float(scipy.stats.t.ppf((1.0 + level) / 2.0, n_seeds - 1))
    return float(scipy.special.ndtr(-z)), float(scipy.special.ndtr(z))


def share_below(resampled: np.ndarray, estimate, times: np.ndarray | None = None) -> np.ndarray:
    """The share of resampled statistics below the estimate, ties counted half (scipy's percentile of score,
    kind 'mean'): float64 (...,) of resampled (..., n_resamples) and estimate (...,); ``times`` (n_resamples,),
    if given, how many resamples each entry stands for. A tie is a resample within `_FLAT` of the estimate:
    with few seeds many resamples hold each seed once (2 in 9 with three seeds, 1 in 26 with five), and the
    order of a sum must not decide on which side of the estimate they fall."""
    estimate = np.asarray(estimate, dtype=np.float64)[..., None]
    slack = _FLAT * np.abs(estimate)
    below, up_to = resampled < estimate - slack, resampled <= estimate + slack
    if times is None:
        return (below.sum(-1) + up_to.sum(-1)) / (2.0 * resampled.shape[-1])
    return (below @ times + up_to @ times) / (2.0 * times.sum())


def acceleration(jackknifed: np.ndarray) -> np.ndarray:
    """BCa's acceleration a from leave-one-seed-out statistics (..., n_seeds): sum(U^3) / (6 sum(U^2)^1.5), U the
    mean of the leave-one-out statistics less each; float64 (...,), NaN where they are all equal."""
    u = jackknifed.mean(axis=-1, keepdims=True) - jackknifed
    with np.errstate(invalid="ignore", divide="ignore"):
        return (u**3).sum(-1) / (6.0 * ((u**2).sum(-1)) ** 1.5)


def bca_levels(below, accel, level: float = LEVEL) -> tuple[np.ndarray, np.ndarray]:
    """BCa's quantile levels (low, high) of the bootstrap distribution, float64 of the inputs' shape: with
    z0 = Phi^-1(``below``, the `share_below`) and a = ``accel`` (`acceleration`), Phi(z0 + (z0 + z)/(1 - a(z0 + z)))
    for z = Phi^-1((1 -+ level)/2) (Efron & Tibshirani 1993, eq. 14.10)."""
    z0, accel = scipy.special.ndtri(below), np.asarray(accel, dtype=np.float64)
    z = float(scipy.special.ndtri((1.0 - level) / 2.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return tuple(scipy.special.ndtr(z0 + (z0 + zz) / (1.0 - accel * (z0 + zz))) for zz in (z, -z))


def _flat(ordered: np.ndarray, estimate) -> np.ndarray:
    """Whether each sorted bootstrap distribution (..., n_resamples) is flat (`_FLAT`) about its estimate (...,)."""
    return ordered[..., -1] - ordered[..., 0] <= _FLAT * np.abs(estimate)


def bca_interval(values, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED,
                 statistic=None) -> Interval:
    """``statistic`` of per-seed ``values`` and its bias-corrected and accelerated bootstrap interval over seeds:
    the quantiles of the resampled statistics at `bca_levels`, the acceleration from leaving out one seed at a
    time. By default the statistic is `bootstrap_means`'s: the mean of (n_seeds,) values, `ratio_of_means` of
    (n_seeds, 2). The resamples are `bootstrap_ci`'s (`resample_seeds`), so this and `bootstrap_ci`'s interval of
    the same values differ only in which quantiles they take. A flat bootstrap distribution gives the percentile
    interval; an interval BCa cannot place (z0 infinite: the estimate beyond every resample) is NaN."""
    values = np.asarray(values, dtype=np.float64)
    if statistic is None:
        statistic = ratio_of_means if values.ndim == 2 else np.mean
    estimate, resampled = _resampled(values, statistic, n_resamples, seed, "bca_interval")
    if resampled is None:
        return Interval(estimate, float("nan"), float("nan"), values.shape[0])
    if _flat(np.sort(resampled), estimate):
        levels = ((1.0 - level) / 2.0, (1.0 + level) / 2.0)
    else:
        jackknifed = np.array([statistic(np.delete(values, i, axis=0)) for i in range(values.shape[0])])
        levels = tuple(float(q) for q in bca_levels(share_below(resampled, estimate), acceleration(jackknifed), level))
    if not all(0.0 <= q <= 1.0 for q in levels):
        return Interval(estimate, float("nan"), float("nan"), values.shape[0])
    low, high = np.quantile(resampled, levels)
    return Interval(estimate, float(low), float(high), values.shape[0])


def sorted_quantile(ordered: np.ndarray, q, cumulative: np.ndarray | None = None) -> np.ndarray:
    """The q-quantiles of sorted rows (m, k), float64 (m,), q a level or one per row (m,): numpy's 'linear'
    quantile (position q (n - 1) of n values), NaN where q is NaN or outside [0, 1]. ``cumulative`` (m, k), if
    given, counts the values up to and including each entry, each entry standing for several equal values: the
    quantiles are then those of the n = cumulative[:, -1] values they stand for (the same n in every row)."""
    m, k = ordered.shape
    n = k if cumulative is None else int(cumulative[0, -1])
    q = np.broadcast_to(np.asarray(q, dtype=np.float64), (m,))
    ok = np.isfinite(q) & (q >= 0) & (q <= 1)
    position = np.where(ok, q, 0.0) * (n - 1)
    below = np.minimum(np.floor(position).astype(np.int64), n - 1)
    above = np.minimum(below + 1, n - 1)
    if cumulative is not None:  # value i of the n is entry j, the first whose cumulative count exceeds i
        below, above = ((cumulative <= i[:, None]).sum(axis=1) for i in (below, above))
    rows = np.arange(m)
    a, b = ordered[rows, below], ordered[rows, above]
    return np.where(ok, a + (position - np.floor(position)) * (b - a), np.nan)


def ratio_intervals(samples, level: float = LEVEL, n_resamples: int = N_RESAMPLES,
                    seed: int = CI_SEED) -> dict[str, np.ndarray]:
    """Every interval of INTERVAL_METHODS of `ratio_of_means`, for each of many samples at once. samples: float
    (n_samples, n_seeds, 2), each sample's per-seed (cost, baseline) means, n_seeds >= 2. Returns method ->
    float64 (n_samples, 2), each sample's (low, high), NaN where the method has none.

    Every sample is resampled with the picks `ratio_interval` draws for n_seeds seeds (`resample_seeds`), so a
    sample's expanded interval is `ratio_interval`'s and its BCa interval `bca_interval`'s, to rounding (a
    resample's sums are taken here as its seed counts times the values)."""
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim != 3 or samples.shape[2] != 2 or samples.shape[1] < 2:
        raise ValueError(f"samples must be (n_samples, n_seeds >= 2, 2) per-seed pairs, got shape {samples.shape}")
    n = samples.shape[1]
    picks = resample_seeds(n, n_resamples, seed)
    counts = (picks[:, :, None] == np.arange(n)).sum(axis=1).astype(np.float64)  # (n_resamples, n_seeds)
    # With few seeds the resamples are few distinct multisets (10 with three seeds, 126 with five): each once.
    distinct, times = np.unique(counts, axis=0, return_counts=True)
    resamples, times = (distinct, times.astype(np.float64)) if 2 * len(distinct) <= n_resamples else (counts, None)
    tail = (1.0 - level) / 2.0
    expanded = expanded_levels(n, level)
    out = {m: np.empty((len(samples), 2)) for m in INTERVAL_METHODS}
    for start in range(0, len(samples), _SAMPLES_AT_ONCE):
        part = slice(start, start + _SAMPLES_AT_ONCE)
        for method, interval in _ratio_intervals(samples[part], resamples, times, tail, expanded).items():
            out[method][part] = interval
    return out


def _ratio_intervals(samples: np.ndarray, resamples: np.ndarray, times: np.ndarray | None, tail: float,
                     expanded: tuple[float, float]) -> dict[str, np.ndarray]:
    """`ratio_intervals` of samples (m, n, 2) with the resamples' seed counts (k, n), each standing for ``times``
    (k,) of the resamples (None: once each), (1 - level) / 2 ``tail`` and `expanded_levels`."""
    m, n, _ = samples.shape
    sums = (samples.transpose(0, 2, 1).reshape(2 * m, n) @ resamples.T).reshape(m, 2, -1)  # (m, 2, k)
    x, y = samples[..., 0], samples[..., 1]
    estimate = x.mean(axis=1) / y.mean(axis=1)
    resampled = sums[:, 0] / sums[:, 1]
    if times is None:
        ordered, cumulative = np.sort(resampled, axis=1), None
    else:
        order = np.argsort(resampled, axis=1)
        ordered, cumulative = np.take_along_axis(resampled, order, axis=1), np.cumsum(times[order], axis=1)
    flat = _flat(ordered, estimate)

    def between(low, high) -> np.ndarray:
        """(m, 2): the quantiles of the resampled ratios at levels low and high (scalars or (m,))."""
        return np.column_stack([sorted_quantile(ordered, q, cumulative) for q in (low, high)])

    loo = (x.sum(1, keepdims=True) - x) / (y.sum(1, keepdims=True) - y)  # (m, n): each seed left out
    low, high = bca_levels(share_below(resampled, estimate, times), acceleration(loo), 1.0 - 2.0 * tail)
    low, high = np.where(flat, tail, low), np.where(flat, 1.0 - tail, high)
    return {"percentile": between(tail, 1.0 - tail), "bca": between(low, high), "expanded": between(*expanded)}


class Coverage(NamedTuple):
    """How one interval method fares on samples drawn from a population (`interval_coverage`)."""

    covered: float
    """Share of draws whose interval holds the population's ratio."""
    truth_below: float
    """Share whose interval lies wholly above it."""
    truth_above: float
    """Share whose interval lies wholly below it."""
    undefined: float
    """Share with no interval (NaN): not covered, nor above or below."""
    mean_width: float
    median_width: float
    """Of the intervals there are, high - low."""


def interval_coverage(pairs, n_seeds: int, n_draws: int, rng: np.random.Generator, level: float = LEVEL,
                      n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> dict[str, Coverage]:
    """How often each method of INTERVAL_METHODS covers a population's ratio of means. pairs: float (m, 2), the
    population's per-seed (cost, baseline) means, its ratio `ratio_of_means(pairs)`; ``n_draws`` samples of
    ``n_seeds`` of its rows, drawn with replacement by ``rng``, get their intervals from `ratio_intervals` (the
    same draws for every method). Returns method -> `Coverage`."""
    pairs = np.asarray(pairs, dtype=np.float64)
    if pairs.ndim != 2 or pairs.shape[1] != 2 or len(pairs) < 2:
        raise ValueError(f"a population must be (n_seeds >= 2, 2) per-seed pairs, got shape {pairs.shape}")
    truth = ratio_of_means(pairs)
    samples = pairs[rng.integers(0, len(pairs), size=(n_draws, n_seeds))]
    found = {}
    for method, interval in ratio_intervals(samples, level, n_resamples, seed).items():
        low, high = interval[:, 0], interval[:, 1]
        defined = ~(np.isnan(low) | np.isnan(high))
        width = (high - low)[defined]
        found[method] = Coverage(float(np.mean((low <= truth) & (truth <= high))), float(np.mean(low > truth)),
                                 float(np.mean(high < truth)), float(1.0 - defined.mean()),
                                 float(width.mean()) if len(width) else math.nan,
                                 float(np.median(width)) if len(width) else math.nan)
    return found
