"""A figure file the user names (a slice map, a cycle's plot): checked before any work,
written atomically, and marked as ours in its metadata, so that a rerun replaces its own file and never a file of
the user's that happens to have the name."""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from workspace.errors import ParameterError

#: The formats a figure may take.
SUFFIXES = (".png", ".svg", ".pdf")


def metadata(mark: str, suffix: str) -> dict:
    """The metadata of each format: the mark, and no timestamps (a rerun writes the same bytes)."""
    return {
        ".png": {"Software": mark},
        ".svg": {"Creator": mark, "Date": None},
        ".pdf": {"Creator": mark, "Producer": None, "CreationDate": None},
    }[suffix]


def is_marked(path, mark: str) -> bool:
    """Whether ``path`` is a figure written with ``mark`` in its metadata."""
    path = Path(path)
    try:
        data = path.read_bytes() if path.stat().st_size < 1 << 26 else b""
    except OSError:
        return False
    return mark.encode() in data


def check_out(out, mark: str, name: str = "out") -> Path:
    """The figure file ``out`` (parameter ``name``) as a Path: a .png, .svg or .pdf name in a writable folder,
    not a folder, and not a file of someone else's (one without ``mark``); ParameterError or OSError before any
    work."""
    if not str(out).strip():
        raise ParameterError(name, "expected a file name (.png, .svg or .pdf), got an empty string")
    out = Path(out)
    if out.suffix.lower() not in SUFFIXES:
        raise ParameterError(name, f"expected a .png, .svg or .pdf file name, got {str(out)!r}")
    if out.is_dir():
        raise ParameterError(name, f"{str(out)!r} is a folder; give a file name such as {str(out / 'figure.png')!r}")
    folder = out.parent if str(out.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise ParameterError(name, f"{str(folder)!r} is a file, not a folder: {str(out)!r} cannot be written")
    if not folder.is_dir():
        raise ParameterError(name, f"the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OSError(errno.EACCES, f"cannot write to the folder {str(folder)!r}: permission denied")
    if out.exists() and not is_marked(out, mark):
        raise ParameterError(
            name,
            f"{str(out)!r} exists and was not written by {mark}; not overwriting it: move it or name another file",
        )
    return out


def save_marked(fig, path, mark: str) -> None:
    """Save the matplotlib figure ``fig`` into ``path`` atomically, with ``mark`` in its metadata."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
        os.close(fd)
        tmp = Path(tmp)
        suffix = path.suffix.lower()
        fig.savefig(tmp, format=suffix[1:], bbox_inches="tight", metadata=metadata(mark, suffix))
        tmp.replace(path)
    except OSError as exc:  # name the file asked for, not the temporary one beside it
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)
