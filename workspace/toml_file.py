"""Reading a TOML input file (a robot, a task): one-line errors for a file that cannot be read or parsed."""

from __future__ import annotations

import difflib
import tomllib
from pathlib import Path


def read_toml(path, label: str, error: type) -> dict:
    """The parsed document of the TOML file ``path``.

    Raises ``error`` (an InputError) with a line starting ``"<label>: "`` when
    the file cannot be read, is not UTF-8 or is not valid TOML.
    """
    try:
        text = (path if hasattr(path, "read_bytes") else Path(path)).read_bytes()
    except OSError as exc:
        raise error(f"{label}: cannot read {str(path)!r}: {exc.strerror}") from None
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
