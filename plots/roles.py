"""Temporary, for plots/claims.py and plots/readings.py until they import forage_report.roles."""
from forage_report.roles import *  # noqa: F401,F403
