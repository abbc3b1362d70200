"""Temporary, for plots/claims.py and plots/readings.py until they import forage_report.pareto."""
from forage_report.pareto import *  # noqa: F401,F403
