"""Shared test set-up: headless plotting, hypothesis profile."""

import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
# helpers shared by test modules in every directory (tests/_shared.py ...)
sys.path.insert(0, str(Path(__file__).resolve().parent))

from hypothesis import settings

settings.register_profile("ci", max_examples=60, deadline=None)
settings.load_profile("ci")
