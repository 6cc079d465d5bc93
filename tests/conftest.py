"""Shared pytest configuration."""

import os

import matplotlib
from hypothesis import settings

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

# Deadlines are off: CI shares two cores, and a slow example is not a failure.
settings.register_profile("cuebench", deadline=None, max_examples=60)
settings.load_profile("cuebench")
