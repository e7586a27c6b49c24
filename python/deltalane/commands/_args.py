"""Integer (and time-budget) arguments of the subcommands, checked while the command line is parsed.

Every integer the core takes is a Rust ``u64``/``usize``: a value outside
``0 … U64_MAX`` cannot even reach it. These argparse types reject such a value,
and a negative or zero count, as a usage error (exit code 2, the option named)
before any work starts. The semantic limits (how many pieces a plan may have,
how many episodes a campaign may play) stay where they are checked for the
Python API too: in the core, or in :func:`deltalane.campaign.spec.check_campaign`.
"""

from __future__ import annotations

import argparse
import math
import numbers
from collections.abc import Callable

from deltalane._core import DeltalaneError

__all__ = [
    "U64_MAX", "check_integer", "describe", "in_range", "non_negative_int", "positive_int", "seed", "seconds",
]  # fmt: skip

U64_MAX = 2**64 - 1
"""The largest integer the core takes (a seed, a sample count, a number of pieces)."""


def check_integer(name: str, value: object, low: int, high: int = U64_MAX) -> int:
    """``value`` as an ``int`` if it is an integer in ``low … high``; otherwise a
    :class:`~deltalane.DeltalaneError` naming ``name`` and the range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
        raise DeltalaneError(f"{name} = {value!r}: expected {describe(low, high)}")
    return int(value)


def in_range(value: object, low: int, high: int) -> bool:
    """Whether ``value`` is an integer (not a bool) in ``low … high``."""
    try:
        check_integer("", value, low, high)
    except DeltalaneError:
        return False
    return True


def describe(low: int, high: int = U64_MAX) -> str:
    """The range ``low … high`` in words, as the error messages give it."""
    if high == U64_MAX:
        return f"an integer ≥ {low} (at most 2^64 − 1)"
    return f"an integer from {low} to {high}"


def _integer_type(low: int, name: str) -> Callable[[str], int]:
    """An argparse type: the text as an integer in ``low … U64_MAX``."""

    def parse(text: str) -> int:
        try:
            value: int | None = int(text, 10)
        except ValueError:
            value = None
        if not in_range(value, low, U64_MAX):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {describe(low)}")
        return value  # type: ignore[return-value]

    parse.__name__ = name  # argparse names the type in some messages
    return parse


non_negative_int = _integer_type(0, "non_negative_int")
"""An integer in 0 … 2^64 − 1."""

positive_int = _integer_type(1, "positive_int")
"""An integer in 1 … 2^64 − 1 (a count: episodes, workers, pieces, samples)."""

seed = non_negative_int
"""A sampler seed: a ``u64``."""


def seconds(text: str) -> float:
    """An argparse type: a wall-clock budget, a finite number of seconds > 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number of seconds > 0")
    return value
