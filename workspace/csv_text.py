"""CSV text the way every table of the project is written: one header row, LF line ends."""

from __future__ import annotations

import csv
import io


def csv_text(header, rows) -> str:
    """The CSV text of ``header`` (column names) and ``rows`` (sequences in the header's order)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def dict_rows_text(rows, header=None, cell=lambda v: v) -> str:
    """The CSV text of dict rows (the header: ``header``, or the first row's keys), each value through ``cell``."""
    header = list(rows[0]) if header is None else list(header)
    return csv_text(header, [[cell(r.get(k, "")) for k in header] for r in rows])
