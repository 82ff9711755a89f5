"""How the property tests search.

`ci`, the default: derandomized (the examples follow from the test's code, so
the same commit draws the same cases on every run and machine), no example
database (nothing a previous run found changes the next one), no deadline
(shared machines are noisy).  `explore`, for local use with
DEASIM_HYPOTHESIS_EXPLORE=1 (DEASIM_HYPOTHESIS_RANDOM=1 too): random, with the
database, and ten times the examples (`examples(n)`)."""

from __future__ import annotations

import os

from hypothesis import settings

EXPLORE = bool(os.environ.get("DEASIM_HYPOTHESIS_EXPLORE") or os.environ.get("DEASIM_HYPOTHESIS_RANDOM"))

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True)
settings.register_profile("explore", derandomize=False, deadline=None, print_blob=True)
settings.load_profile("explore" if EXPLORE else "ci")


def examples(n: int) -> int:
    """n examples in CI, ten times as many when exploring."""
    return 10 * n if EXPLORE else n
