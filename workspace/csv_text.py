"""CSV text the way every table of the project is written: one header row, LF line ends, and an
undefined number (NaN) as an empty cell, never the word "nan"."""

from __future__ import annotations

import csv
import io
import math


def csv_text(header, rows) -> str:
    """The CSV text of ``header`` (column names) and ``rows`` (sequences in the header's order)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows([[_cell(v) for v in r] for r in rows])
    return buf.getvalue()


def _cell(value):
    """NaN (undefined) as an empty cell; everything else as it is."""
    return "" if isinstance(value, float) and math.isnan(value) else value


def number(value, spec: str = "") -> str:
    """A number as CSV text: ``format(value, spec)`` (``repr`` when ``spec`` is empty: exact), NaN as empty."""
    v = float(value)
    if math.isnan(v):
        return ""
    return format(v, spec) if spec else repr(v)


def dict_rows_text(rows, header=None, cell=lambda v: v) -> str:
    """The CSV text of dict rows (the header: ``header``, or the first row's keys), each value through ``cell``."""
    header = list(rows[0]) if header is None else list(header)
    return csv_text(header, [[cell(r.get(k, "")) for k in header] for r in rows])


def shown(value, spec: str) -> str:
    """A number for a text table: ``format(value, spec)``, or "-" where it is undefined (NaN)."""
    v = float(value)
    return "-" if math.isnan(v) else format(v, spec)
