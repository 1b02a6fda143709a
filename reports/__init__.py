"""The command line ``deltasens`` and (later) the figures and reports."""
