import os

# Headless plotting in tests; numba kernels compile once and are cached in __pycache__.
os.environ.setdefault("MPLBACKEND", "Agg")
