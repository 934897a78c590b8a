"""Certified regions on the paper's oscillator design: time of the exact c intervals, and time and undecided
share of the (c, theta) boxes against the number of boxes.

    python benchmarks/interval_region.py [--c-high 10] [--boxes 500,2000,8000,32000]

Seconds are for orientation only (a shared machine): the undecided share at a number of boxes is the figure.
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction
from pathlib import Path

from sim import load_case
from verify import Status
from verify.interval_region import box_region, c_region

DESIGN = Path(__file__).resolve().parents[1] / "theorems/papers/mustafa_modares/scenarios/oscillator-attack-3-compensated.toml"


def main() -> None:
    """Print one row per measurement."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--c-high", type=Fraction, default=Fraction(10))
    parser.add_argument("--boxes", default="500,2000,8000,32000")
    args = parser.parse_args()
    case = load_case(DESIGN)
    window = (Fraction(0), args.c_high)
    for resilient in (False, True):
        start = time.perf_counter()
        region = c_region(case, *window, resilient=resilient, zero_mode=False)
        print(f"c in [0, {args.c_high}] {region.check}: {region.describe()} "
              f"({len(region.pieces)} pieces, {time.perf_counter() - start:.3f} s)")
    for count in (int(x) for x in args.boxes.split(",")):
        start = time.perf_counter()
        boxes = box_region(case, window, (Fraction(0), Fraction(1)), tolerance=Fraction(1, 10**6), zero_mode=False,
                           max_boxes=count)
        print(f"(c, theta) in [0, {args.c_high}] x [0, 1], {boxes.decided_boxes} boxes decided: undecided "
              f"{100 * boxes.share(Status.INCONCLUSIVE):.3f} %, proved {100 * boxes.share(Status.PROVED):.2f} %, "
              f"refuted {100 * boxes.share(Status.REFUTED):.2f} %, {time.perf_counter() - start:.2f} s")


if __name__ == "__main__":
    main()
