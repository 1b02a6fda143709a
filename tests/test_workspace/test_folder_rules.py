"""workspace.folder's rules one by one, in process (the commands' folder behaviour end to end is in
tests/test_reports/test_folders.py): what a manifest may name, who holds a lock, what a refusal says,
and the removal of saved runs."""

import fcntl
import os

import pytest

from workspace.errors import FolderBusyError, ParameterError
from workspace.folder import CHUNKS, LOCK, MANIFEST, OutputFolder, _holder, _inside


@pytest.mark.parametrize(
    "name, ok",
    [
        ("a.png", True),
        ("figures/map.png", True),
        ("designs/17.toml", True),
        (None, False),
        (5, False),
        (b"a.png", False),
        ("", False),
        ("/etc/passwd", False),
        ("\\share\\x", False),
        ("../outside.txt", False),
        ("figures/../../x", False),
        (".deltasens-chunks-1/chunk-000001.npz", False),
        (MANIFEST, False),
    ],
)
def test_what_a_manifest_may_name(name, ok):
    assert _inside(name) is ok


def test_who_holds_a_lock(tmp_path):
    lock = tmp_path / LOCK
    assert _holder(lock) == "a process that has not said who it is yet"  # no file
    lock.write_text("\n")
    assert _holder(lock) == "a process that has not said who it is yet"  # said nothing yet
    lock.write_text("  pid 4242 on host-a, deltasens report  \n")
    assert _holder(lock) == "pid 4242 on host-a, deltasens report"


def test_a_busy_folder_names_its_holder(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}):
        (out / LOCK).write_text("pid 99 on this machine")  # as the holder writes it
        with pytest.raises(FolderBusyError, match=r"in use by another deltasens run \(pid 99 on this machine\)"):
            OutputFolder(out, "workspace", {"robot": 1}).open()


def test_a_refusal_names_the_folder_and_the_file(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}) as folder:
        stage = folder.staging()
        (stage / "cfw.csv").write_text("ours")
        folder.install(stage, ["cfw.csv"])
    (out / "cfw.csv").write_text("changed by the user")
    (out / "notes.txt").write_text("the user's")
    with OutputFolder(out, "workspace", {"robot": 1}) as folder:
        for name, why in (
            ("notes.txt", "deltasens did not write"),
            ("cfw.csv", "was changed since deltasens wrote it"),
        ):
            with pytest.raises(ParameterError) as info:
                folder.refuse_overwriting([name])
            text = str(info.value)
            assert f"{str(out)!r} already holds {name!r}, which {why}; not overwriting it" in text
            assert info.value.parameter == "out"


def test_saved_runs_are_removed_and_the_stale_ones_said(tmp_path, capsys):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}) as folder:
        sizes = {"a": 3 * 2**20, "b": 2**19, "mine": 1000}
        for key, size in sizes.items():
            run = out / f"{CHUNKS}{key}"
            run.mkdir()
            (run / "chunk-000000.npz").write_bytes(b"x" * size)
        folder.remove_saved_runs(out / f"{CHUNKS}mine")  # quiet by default: nothing said
        assert capsys.readouterr().err == ""
        assert not any(p.name.startswith(CHUNKS) for p in out.iterdir())
        for key, size in sizes.items():
            run = out / f"{CHUNKS}{key}"
            run.mkdir()
            (run / "chunk-000000.npz").write_bytes(b"x" * size)
        folder.remove_saved_runs(out / f"{CHUNKS}mine", quiet=False)
        err = capsys.readouterr().err
        # the two other runs, 3.5 MiB between them; this run's own chunks are not "stale"
        assert "removed the saved chunks of 2 interrupted run(s) with other arguments (3.5 MiB)" in err
        assert not any(p.name.startswith(CHUNKS) for p in out.iterdir())
        folder.remove_saved_runs(None, quiet=False)  # nothing left: nothing said
        assert capsys.readouterr().err == ""


def test_a_lock_is_released_and_its_file_removed(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}):
        fd = os.open(out / LOCK, os.O_RDWR)
        with pytest.raises(BlockingIOError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.close(fd)
    assert not (out / LOCK).exists()
