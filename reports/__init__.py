"""The command line ``deltasens``, its figures and reports: what a user reads (the only package that speaks of flags)."""
