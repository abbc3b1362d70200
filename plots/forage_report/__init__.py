"""forage's analysis: the claims of the paper decided from run directories read through
forage_results.

    stats     intervals and tests as pure functions on arrays (coverage-tested)
    power     the power of the plan's tests, pure functions
    plan      the confirmatory plan (suites/confirmatory/plan.toml) as records
    sizing    the plan's power analysis on a pilot

Run as `python3 -m forage_report SUBCOMMAND` with plots/ on PYTHONPATH (the Makefile
does this).
"""
