"""What the benchmarks share in their summaries: the mean of the measured (finite) values and the
``--budget-s`` option (``make bench`` gives each script a time budget, ``GUNBU_BENCH_BUDGET_S``).

Not a benchmark itself (``run_all`` runs only ``bench_*.py``); the scripts put ``bench/`` on the path.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Iterable

import numpy as np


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
