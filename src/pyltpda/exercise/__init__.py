"""The operational exercise: a mission simulated at one site, analysed blind at another.

See docs/exercise.md.  ``pyltpda exercise`` runs both roles; :func:`generate` and
:func:`analyse` are the two roles, :func:`update` rebuilds the results on the second (full)
delivery, :func:`run_exercise` is the whole exercise with its report.
"""

from __future__ import annotations

from pyltpda.exercise.analysis import Analysis, analyse, find_telemetry
from pyltpda.exercise.deliveries import Update, superseded, update
from pyltpda.exercise.generation import GenerationResult, generate
from pyltpda.exercise.montecarlo import MonteCarloResult, montecarlo, realisation
from pyltpda.exercise.run import ExerciseResult, run_exercise, verify_results
from pyltpda.exercise.schedule import (
    FIT_PARAMETERS,
    PRIOR,
    REALISTIC,
    Day,
    Truth,
    default_schedule,
    draw_truth,
    read_truth,
    seal_truth,
)

__all__ = ["FIT_PARAMETERS", "PRIOR", "REALISTIC", "Analysis", "Day", "ExerciseResult",
           "GenerationResult", "MonteCarloResult", "Truth", "Update", "analyse", "default_schedule",
           "draw_truth", "find_telemetry", "generate", "montecarlo", "read_truth", "realisation",
           "run_exercise", "seal_truth", "superseded", "update", "verify_results"]
