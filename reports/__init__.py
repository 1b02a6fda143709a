"""The command line ``deltasens``, its figures and reports (the only package that speaks of flags)."""
