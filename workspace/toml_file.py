"""Reading a TOML input file (a robot, a task): one-line errors for a file that cannot be read or parsed."""

from __future__ import annotations

import difflib
import os
import tomllib
from pathlib import Path

#: A robot or task file is a page of TOML; anything larger is not one (and /dev/zero never ends).
MAX_BYTES = 1 << 20


def read_toml(path, label: str, error: type) -> dict:
    """The parsed document of the TOML file ``path``.

    Raises ``error`` (an InputError) with a line starting ``"<label>: "`` when
    the file cannot be read, is not UTF-8 or is not valid TOML.
    """
    if not hasattr(path, "read_bytes") and not isinstance(path, (str, os.PathLike)):
        raise error(f"{label}: expected a file name, got {path!r}")
    if not str(path).strip():
        raise error(f"{label}: expected a file name, got an empty string")
    try:
        with (path if hasattr(path, "read_bytes") else Path(path)).open("rb") as f:
            text = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise error(f"{label}: cannot read {str(path)!r}: {exc.strerror}") from None
    if len(text) > MAX_BYTES:  # /dev/zero, or a data file given by mistake
        raise error(f"{label}: {str(path)!r} is larger than {MAX_BYTES // 2**20} MiB; a {label} is a short TOML text")
    try:
        return tomllib.loads(text.decode("utf-8-sig"))  # a byte-order mark (some editors write one) is not text
    except UnicodeDecodeError:
        raise error(f"{label}: {str(path)!r} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{label}: {str(path)!r} is not valid TOML: {exc}") from None


def unknown_key(label: str, error: type, where: str, key: str, known) -> None:
    """Raise ``error`` for the unknown key ``where + key``, naming the known key one typo away if there is one.

    ``where`` is the section's prefix (``"geometry."``, or ``""`` at the top level).
    """
    close = difflib.get_close_matches(key, list(known), n=1)
    hint = f" (did you mean `{where}{close[0]}`?)" if close else ""
    raise error(f"{label}: unknown key `{where}{key}`{hint}")
