"""What the benchmarks share in their summaries: the mean of the measured (finite) values and the
``--budget-s`` option (``make bench`` gives each script a time budget, ``GUNBU_BENCH_BUDGET_S``).

Not a benchmark itself (``run_all`` runs only ``bench_*.py``); the scripts put ``bench/`` on the path.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

import numpy as np

T = TypeVar("T")


def finite_mean(values: Iterable[object]) -> float:
    """The mean of the numbers among ``values`` that are finite (None, NaN and ±inf are not measured);
    NaN when there is none."""
    vals = [float(v) for v in values if isinstance(v, int | float | np.number) and math.isfinite(float(v))]
    return float(np.mean(vals)) if vals else float("nan")


def add_budget_option(ap: argparse.ArgumentParser, help: str) -> None:
    """``--budget-s``: seconds after which the script starts no new song (default $GUNBU_BENCH_BUDGET_S)."""
    ap.add_argument(
        "--budget-s",
        type=float,
        default=float(os.environ.get("GUNBU_BENCH_BUDGET_S", 0) or 0),
        help=help,
    )


_STARTED = time.perf_counter()  # the collector's clock starts with the process; this is close to it


class Budget:
    """The share of ``make bench``'s time this script may take (``GUNBU_BENCH_BUDGET_S``, 0 = none),
    so that a sweep stops *before* the collector stops it and still prints its section.

    ``take(items)`` yields the items of a sweep while one more still fits: the time used since the
    process started plus the longest item so far, with a margin for the summary; ``taken`` counts
    the items it gave. ``fits(next_s)`` is the same question for a caller that times its own items
    (a pool of workers). ``note()`` is the sentence a section carries when the sweep was cut short.
    """

    def __init__(self, seconds: float | None = None, margin_s: float = 8.0) -> None:
        env = float(os.environ.get("GUNBU_BENCH_BUDGET_S", 0) or 0)
        self.seconds = env if seconds is None else float(seconds)
        self.margin_s = margin_s
        self.longest_s = 0.0
        self.taken = 0

    def used_s(self) -> float:
        return time.perf_counter() - _STARTED

    def fits(self, next_s: float | None = None) -> bool:
        """Whether an item as long as ``next_s`` (default: the longest so far, ×1.25) still fits."""
        if self.seconds <= 0:
            return True
        need = 1.25 * self.longest_s if next_s is None else next_s
        return self.used_s() + need + self.margin_s < self.seconds

    def take(self, items: Iterable[T]) -> Iterator[T]:
        """The items, one at a time, while one more as long as the longest so far fits; each item's
        time (from when it is given to when the next is asked for) becomes the longest if it is."""
        for item in items:
            if not self.fits():
                return
            t0 = time.perf_counter()
            self.taken += 1
            yield item
            self.longest_s = max(self.longest_s, time.perf_counter() - t0)

    def note(self, done: int, total: int, unit: str, command: str) -> str:
        """'' when every item was measured, else the sentence saying how many and how to get them all."""
        if done >= total:
            return ""
        return (
            f"_Measured {done} of {total} {unit} within this script's share of `make bench` "
            f"({self.seconds:.0f} s); `{command}` alone measures all of them._"
        )
