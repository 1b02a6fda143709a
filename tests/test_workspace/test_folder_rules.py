"""workspace.runs.folder's rules one by one, in process (the commands' folder behaviour end to end is in
tests/test_reports/test_folders.py): what a manifest may name, who holds a lock, what a refusal says,
and the removal of saved runs."""

import fcntl
import os

import pytest

from workspace.errors import FolderBusyError, ParameterError
from workspace.runs.folder import CHUNKS, LOCK, MANIFEST, OutputFolder, _holder, _inside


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


def _install(folder, files: dict):
    stage = folder.staging()
    for name, text in files.items():
        (stage / name).parent.mkdir(parents=True, exist_ok=True)
        (stage / name).write_text(text)
    folder.install(stage, list(files))


def test_install_checks_every_name_first(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}) as folder:
        stage = folder.staging()
        (stage / "a.csv").write_text("a")
        with pytest.raises(RuntimeError, match=r"not staged: \['b.csv'\]"):
            folder.install(stage, ["a.csv", "b.csv"])
        with pytest.raises(RuntimeError, match=r"names repeated or not staged: \['a.csv', 'a.csv'\]"):
            folder.install(stage, ["a.csv", "a.csv"])
        assert not (out / "a.csv").exists()  # a caller's mistake moves nothing


def test_install_moves_nested_files_drops_the_last_runs_and_cleans_up(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "report", {"robot": 1}) as folder:
        _install(folder, {"figures/deep/map.png": "1", "old.csv": "2"})
        assert (out / "figures" / "deep" / "map.png").read_text() == "1"
        assert not (out / ".deltasens-partial").exists()  # the staging folder is gone
        _install(folder, {"figures/deep/map.png": "3"})
        assert not (out / "old.csv").exists() and (out / "figures" / "deep" / "map.png").read_text() == "3"
        _install(folder, {"new.csv": "4"})  # a file of ours already gone is no fault
        (out / "new.csv").unlink()
        _install(folder, {"other.csv": "5"})
        assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["figures", "other.csv"]


def test_install_refuses_at_the_end_what_the_user_changed_meanwhile(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}) as folder:
        _install(folder, {"b.csv": "ours", "c.csv": "ours"})
        (out / "c.csv").write_text("the user's now")  # of the last run, not written again, changed
        (out / "b.csv").write_text("the user's too")
        (out / "a.csv").write_text("the user's own")  # appeared meanwhile, where this run writes
        stage = folder.staging()
        (stage / "a.csv").write_text("new")
        with pytest.raises(ParameterError, match=r"holds 'a.csv', which deltasens did not write"):
            folder.install(stage, ["a.csv"])  # the first of the three by name
        stage = folder.staging()
        (stage / "d.csv").write_text("new")
        with pytest.raises(ParameterError, match=r"holds 'b.csv', which was changed since deltasens wrote it"):
            folder.install(stage, ["d.csv"])
        assert (out / "c.csv").read_text() == "the user's now" and not (out / "d.csv").exists()


def test_a_symlinked_folder_is_announced_unless_quiet(tmp_path, capsys):
    target = tmp_path / "real"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    with OutputFolder(link, "workspace", {"robot": 1}) as folder:
        folder.say_followed(quiet=True)
        assert capsys.readouterr().err == ""
        folder.say_followed()
        assert capsys.readouterr().err == f"deltasens: {str(link)!r} is a symlink: writing into {str(target)!r}\n"
    with OutputFolder(tmp_path / "plain", "workspace", {"robot": 1}) as folder:
        folder.say_followed()
        assert capsys.readouterr().err == ""


def test_a_failed_write_names_the_file(tmp_path):
    from workspace.runs.folder import write_file

    path = tmp_path / "missing" / "x.csv"
    for data in ("text", b"bytes"):
        with pytest.raises(OSError) as info:
            write_file(path, data)
        assert info.value.errno == 2 and info.value.filename == str(path)
        assert info.value.strerror == "No such file or directory"
    write_file(tmp_path / "y.bin", b"\x00\x01")
    assert (tmp_path / "y.bin").read_bytes() == b"\x00\x01"


def test_a_stamp_tells_files_of_one_size_apart(tmp_path):
    import hashlib

    from workspace.runs.folder import _stamp

    a, b = tmp_path / "a", tmp_path / "b"
    big = os.urandom(3 * 2**20 + 5)  # over several blocks
    a.write_bytes(big)
    b.write_bytes(big[:-1] + bytes([big[-1] ^ 1]))
    assert _stamp(a) == [len(big), hashlib.sha256(big).hexdigest()]
    assert _stamp(a) != _stamp(b)


def _legacy(tmp_path, robot_name):
    """A folder written before manifests: its marker, two of its named files, a file of the user's."""
    import json

    legacy = tmp_path / "legacy"
    (legacy / "figures").mkdir(parents=True)
    (legacy / "summary.json").write_text(json.dumps({"robot": {"name": robot_name}}))
    (legacy / "report.md").write_text("old")
    (legacy / "figures" / "eta.png").write_bytes(b"old")
    (legacy / "NOTES.txt").write_text("mine")
    rules = {
        "report": (
            "summary.json",
            lambda p: ["summary.json", "report.md", "figures/eta.png", "figures/never-written.png"],
            lambda p: json.loads((p / "summary.json").read_text())["robot"],
        )
    }
    return legacy, rules


def test_a_folder_written_before_manifests_is_taken_as_its_kinds(tmp_path):
    import json

    legacy, rules = _legacy(tmp_path, "paper")
    with OutputFolder(legacy, "report", identity={"name": "paper"}, legacy=rules) as folder:
        # the named files that are there are the last run's; the user's file is not
        assert folder.previous == ["summary.json", "report.md", "figures/eta.png"]
        assert folder.user_files() == ["NOTES.txt"]
        stage = folder.staging()
        (stage / "report.md").write_text("new")
        folder.install(stage, ["report.md"])
    assert (legacy / "report.md").read_text() == "new" and (legacy / "NOTES.txt").read_text() == "mine"
    assert not (legacy / "summary.json").exists() and not (legacy / "figures" / "eta.png").exists()  # the last run's
    man = json.loads((legacy / MANIFEST).read_text())
    assert man["kind"] == "report" and man["files"] == ["report.md"] and man["identity"] == {"name": "paper"}


def test_a_legacy_folder_of_another_robot_or_command_is_refused(tmp_path):
    legacy, rules = _legacy(tmp_path, "someone else's")
    with pytest.raises(ParameterError, match='holds the report of a different robot \\("someone else\'s"\\)'):
        OutputFolder(legacy, "report", identity={"name": "paper"}, legacy=rules).open()
    with pytest.raises(ParameterError, match="is not empty"):  # to another command it is no folder of deltasens'
        OutputFolder(legacy, "usable", identity={"name": "paper"}).open()
    assert (legacy / "report.md").read_text() == "old" and not (legacy / MANIFEST).exists()
