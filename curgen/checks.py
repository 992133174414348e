"""The checks every config value and argument goes through: each raises ValueError with one line naming the
value and what is allowed, "{name} = {value!r} is not allowed: it must be ...", and returns nothing.

It imports nothing of curgen, so every layer, the world included, can use it. Booleans are never numbers here
(``True`` is not the integer 1 of a count), and NumPy's integer and float scalars pass where Python's do.
"""

from __future__ import annotations

import argparse
import math
import numbers
from collections.abc import Callable, Collection, Sequence


class OneLineParser(argparse.ArgumentParser):
    """An argparse parser whose every error, a bad flag or one its program raises through `error`, is one line,
    "{label}: error: {message}", and exit code 2: never a usage dump or a traceback."""

    def __init__(self, *args, label: str, **kwargs):
        super().__init__(*args, **kwargs)
        self.label = label

    def error(self, message: str):
        self.exit(2, f"{self.label}: error: {message}\n")


def _refuse(name: str, value, allowed: str, why: str = "") -> None:
    raise ValueError(f"{name} = {value!r} is not allowed: it must be {allowed}{why}")


def is_int(value) -> bool:
    """An integer (Python's or NumPy's), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_number(value) -> bool:
    """A finite real number (Python's or NumPy's, integer or float), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def check_int(name: str, value, low: int, high: int | None = None, why: str = "") -> None:
    """``value`` must be an integer in low..high (no upper bound if ``high`` is None). ``why``, if given, is
    appended to the message, e.g. " (there are 625 test tasks)"."""
    # A plain int is decided without the slower isinstance of an ABC: every student training checks its seeds.
    if (type(value) is int or is_int(value)) and value >= low and (high is None or value <= high):
        return
    if high is not None:
        allowed = f"an integer in {low}..{high}"
    else:
        allowed = {1: "a positive integer", 0: "a non-negative integer"}.get(low, f"an integer >= {low}")
    _refuse(name, value, allowed, why)


def check_number(name: str, value, low: float | None = None, high: float | None = None, *,
                 low_open: bool = False, high_open: bool = False, why: str = "") -> None:
    """``value`` must be a finite number within the bounds given: ``low`` and ``high`` are included unless
    ``low_open``/``high_open`` (either bound may be None, no bound)."""
    if (is_number(value) and (low is None or value > low or (value == low and not low_open))
            and (high is None or value < high or (value == high and not high_open))):
        return
    if low is not None and high is not None:
        allowed = f"lie in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    elif low == 0 and low_open:
        allowed = "be a positive number"
    elif low is not None:
        allowed = f"be a number {'>' if low_open else '>='} {low:g}"
    elif high is not None:
        allowed = f"be a number {'<' if high_open else '<='} {high:g}"
    else:
        allowed = "be a finite number"
    raise ValueError(f"{name} = {value!r} is not allowed: it must {allowed}{why}")


def check_unit_interval(name: str, value, why: str = "") -> None:
    """``value`` must be a number in [0, 1] (a probability, a fraction, a decay rate)."""
    check_number(name, value, 0.0, 1.0, why=why)


def check_bool(name: str, value, why: str = "") -> None:
    """``value`` must be True or False (a switch; 0 and 1 are not)."""
    if not isinstance(value, bool):
        _refuse(name, value, "True or False", why)


def check_str(name: str, value, why: str = "") -> None:
    """``value`` must be a non-empty string."""
    if not (isinstance(value, str) and value):
        _refuse(name, value, "a non-empty string", why)


def check_choice(name: str, value, choices: Collection, why: str = "") -> None:
    """``value`` must be one of ``choices``."""
    try:
        ok = value in choices
    except TypeError:  # an unhashable value asked of a set or dict of choices
        ok = False
    if not ok:
        _refuse(name, value, f"one of {list(choices)!r}", why)


def check_tuple(name: str, values, item: Callable[[object], bool], items: str, *, length: int | None = None,
                at_least: int = 1, distinct: bool = False, why: str = "") -> None:
    """``values`` must be a tuple whose every element passes ``item``: of exactly ``length`` elements if given,
    else of at least ``at_least``; no element twice if ``distinct``. ``items`` says what the elements must be,
    in the plural, e.g. "integers in 0..9"."""
    ok = isinstance(values, tuple) and (len(values) == length if length is not None else len(values) >= at_least)
    ok = ok and all(item(v) for v in values) and (not distinct or len(set(values)) == len(values))
    if not ok:
        count = str(length) if length is not None else f"at least {at_least}"
        _refuse(name, values, f"a tuple of {count} {'distinct ' if distinct else ''}{items}", why)


def check_seeds(name: str, seeds, at_least: int, high: int) -> None:
    """``seeds`` must be a tuple of at least ``at_least`` distinct integer seeds in 0..high."""
    check_tuple(name, seeds, lambda s: is_int(s) and 0 <= s <= high, f"integers in 0..{high}", at_least=at_least,
                distinct=True)


def check_names(name: str, values: Sequence, choices: Collection, why: str = "") -> None:
    """``values`` must be a tuple of at least one name, each one of ``choices``."""
    check_tuple(name, values, lambda v: isinstance(v, str) and v in choices, f"names from {list(choices)!r}",
                why=why)
