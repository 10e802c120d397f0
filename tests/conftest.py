import os

# Headless plotting in tests; numba kernels compile once and are cached in __pycache__.
os.environ.setdefault("MPLBACKEND", "Agg")

# Property-based tests stay small by default; HYPOTHESIS_PROFILE=long runs them longer (a benchmark
# run: the fuzz tests of issue 23 read it to scale their examples and kills).
from hypothesis import settings

settings.register_profile("long", max_examples=500, deadline=None)
# CI draws the same examples every run (a red build is reproducible); `HYPOTHESIS_PROFILE=long` explores.
settings.register_profile("ci", derandomize=True, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
