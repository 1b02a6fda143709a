"""workspace.runs.folder's refusals word for word (the user reads them: each names the folder and what to do), the
rule for folders written file by file (designs/, numbered by rank), and files_under."""

import errno
import json
import os

import pytest
from test_folder_rules import _install

from workspace.errors import FolderBusyError, ParameterError
from workspace.runs.folder import CHUNKS, LOCK, MANIFEST, STAGING, OutputFolder, files_under


def _refusal(path, kind="report", identity=None, parameter="out") -> str:
    with pytest.raises(ParameterError) as err:
        OutputFolder(path, kind, identity, parameter=parameter).open()
    assert err.value.parameter == parameter
    return str(err.value)


def test_each_refusal_names_the_folder_and_what_to_do(tmp_path):
    assert _refusal("  ", parameter="out-dir") == "`out-dir`: expected a folder name, got an empty string"
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    assert _refusal(afile) == f"`out`: {str(afile)!r} exists and is not a folder"
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("the user's")
    (theirs / "b.txt").write_text("the user's")
    assert _refusal(theirs) == (
        f"`out`: {str(theirs)!r} is not empty ('b.txt' ...) and holds no deltasens outputs; not writing there: "
        "choose a new folder"
    )
    other = tmp_path / "other"
    with OutputFolder(other, "usable", {"name": "paper"}) as folder:
        _install(folder, {"cylinder.json": "{}"})
    assert _refusal(other, "report", {"name": "paper"}) == (
        f"`out`: {str(other)!r} holds the outputs of `deltasens usable`; `deltasens report` does not write there: "
        "choose another folder"
    )
    assert _refusal(other, "usable", {"name": "mine"}) == (
        f"`out`: {str(other)!r} holds the usable of a different robot ('paper'); choose another folder or delete it"
    )
    task = tmp_path / "task"
    with OutputFolder(task, "optimize", ["a task", 1]) as folder:
        _install(folder, {"front.csv": ""})
    assert _refusal(task, "optimize", ["another task", 2]) == (
        f"`out`: {str(task)!r} holds the optimize of a different task; choose another folder or delete it"
    )
    with OutputFolder(task, "optimize", ["a task", 1]):  # its own task: taken again
        pass
    empty = tmp_path / "empty"
    with OutputFolder(empty, "report", {"name": "paper"}):  # nothing written: the claim is withdrawn
        pass
    assert not (empty / MANIFEST).exists()
    with OutputFolder(empty, "usable", {"name": "other"}):  # so another command may have the folder
        pass
    bad = tmp_path / "bad"
    bad.mkdir()
    for doc in ([], {"files": "a.csv"}, {"files": ["../outside.csv"]}):
        (bad / MANIFEST).write_text(json.dumps(doc))
        assert _refusal(bad) == f"`out`: {str(bad / MANIFEST)!r} is not a deltasens manifest; not writing there"


def test_a_busy_folder_is_named_with_its_holder(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "workspace", {"robot": 1}):
        (out / LOCK).write_text("pid 99 on this machine")
        with pytest.raises(FolderBusyError) as err:
            OutputFolder(out, "workspace", {"robot": 1}, parameter="out-dir").open()
    assert str(err.value) == (
        f"`out-dir`: {str(out)!r} is in use by another deltasens run (pid 99 on this machine); wait for it to "
        "finish or choose another folder"
    )
    assert err.value.parameter == "out-dir"


def test_a_folder_written_file_by_file_holds_only_ours(tmp_path):
    """``folders``: where the run writes files whose names are not known yet (designs/1.toml ...): every file in
    them must be one of the last run's, as deltasens left it; a file where such a folder should be is refused."""
    out = tmp_path / "out"
    with OutputFolder(out, "optimize", ["task"]) as folder:
        _install(folder, {"designs/1.toml": "a", "designs/2.toml": "b", "front.csv": "c"})
        folder.refuse_overwriting(["front.csv"], folders=["designs"])  # all ours: no refusal
    (out / "designs" / "deep").mkdir()
    (out / "designs" / "deep" / "mine.toml").write_text("the user's")
    (out / "designs" / "0.toml").write_text("the user's too")
    with OutputFolder(out, "optimize", ["task"]) as folder:
        with pytest.raises(ParameterError) as err:
            folder.refuse_overwriting(["front.csv"], folders=["designs"])
        assert str(err.value) == (  # the first of the user's by name
            f"`out`: {str(out)!r} already holds 'designs/0.toml', which deltasens did not write; not overwriting "
            "it: move it or choose another folder"
        )
        (out / "designs" / "0.toml").unlink()
        with pytest.raises(ParameterError, match="'designs/deep/mine.toml', which deltasens did not write"):
            folder.refuse_overwriting([], folders=["designs"])
        (out / "designs" / "deep" / "mine.toml").unlink()
        (out / "designs" / "2.toml").write_text("edited by the user")
        with pytest.raises(ParameterError, match="'designs/2.toml', which was changed since deltasens wrote it"):
            folder.refuse_overwriting([], folders=["designs", "figures"])
        (out / "designs" / "2.toml").write_text("b")  # as deltasens wrote it: ours again
        folder.refuse_overwriting(["front.csv", "designs"], folders=["designs"])
        (out / "summary.json").write_text("the user's")  # a file of theirs among the names, the folder ours
        with pytest.raises(ParameterError, match="already holds 'summary.json', which deltasens did not write"):
            folder.refuse_overwriting(["summary.json"], folders=["designs"])
        (out / "summary.json").unlink()
        (out / "figures").mkdir()  # an empty folder where the run writes files: nothing to overwrite
        folder.refuse_overwriting(["figures"], folders=["figures"])
        (out / "figures").rmdir()
        (out / "figures").write_text("a file where a folder goes")
        with pytest.raises(ParameterError, match="already holds 'figures', which deltasens did not write"):
            folder.refuse_overwriting([], folders=["designs", "figures"])


def test_files_under_lists_every_file_below_sorted(tmp_path):
    for name in ("b.txt", "a/z.txt", "a/b/c.txt"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("x")
    (tmp_path / "empty").mkdir()
    assert files_under(tmp_path) == ["a/b/c.txt", "a/z.txt", "b.txt"]
    assert files_under(tmp_path, "designs") == ["designs/a/b/c.txt", "designs/a/z.txt", "designs/b.txt"]
    assert files_under(tmp_path / "empty") == []


def test_a_folder_this_run_made_and_left_empty_is_removed(tmp_path):
    made = tmp_path / "a" / "b" / "new"  # parents made too
    with OutputFolder(made, "report", {"name": "paper"}) as folder:
        assert made.is_dir() and folder.path == made
    assert not made.exists() and (tmp_path / "a" / "b").is_dir()
    kept = tmp_path / "kept"
    kept.mkdir()
    with OutputFolder(kept, "report", {"name": "paper"}):
        pass
    assert kept.is_dir() and not any(kept.iterdir())  # the user's empty folder stays, empty
    afile = tmp_path / "file"
    afile.write_text("x")
    with pytest.raises(OSError) as err:
        OutputFolder(afile / "sub", "report").open()
    assert err.value.errno == errno.ENOTDIR  # the cause's number kept, and its words after the folder's name
    assert err.value.strerror == f"cannot create {str(afile / 'sub')!r}: {os.strerror(errno.ENOTDIR)}"


def test_a_claim_is_withdrawn_only_when_nothing_stands_behind_it(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "report", {"name": "paper"}) as folder:
        saved = out / f"{CHUNKS}1"  # a run's saved chunks: the claim guards them for the rerun
        saved.mkdir()
        folder.staging()  # and a staging folder, which close removes
    assert (out / MANIFEST).exists() and saved.is_dir() and not (out / STAGING).exists()
    assert not (out / LOCK).exists()
    with OutputFolder(tmp_path / "done", "report", {"name": "paper"}) as folder:
        _install(folder, {"a.csv": "ours"})
    with OutputFolder(tmp_path / "done", "report", {"name": "paper"}):
        pass  # a rerun that writes nothing: the last run's outputs are still ours
    assert (tmp_path / "done" / MANIFEST).exists()


def test_an_interrupted_rerun_keeps_what_the_last_run_wrote(tmp_path):
    """A rerun stopped after its start (its saved chunks left) must still tell the last run's files, as
    deltasens left them, from ones the user changed since: the manifest it rewrites at its start keeps their
    stamps."""
    out = tmp_path / "out"
    with OutputFolder(out, "report", {"name": "paper"}) as folder:
        _install(folder, {"a.csv": "ours"})
    with OutputFolder(out, "report", {"name": "paper"}):
        (out / f"{CHUNKS}2").mkdir()  # stopped here
    assert json.loads((out / MANIFEST).read_text())["stamps"]["a.csv"][0] == 4
    (out / "a.csv").write_text("edited by the user")
    with OutputFolder(out, "report", {"name": "paper"}) as folder:
        with pytest.raises(ParameterError, match="'a.csv', which was changed since deltasens wrote it"):
            folder.refuse_overwriting(["a.csv"])


def test_a_manifest_may_leave_out_its_files(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / MANIFEST).write_text(json.dumps({"kind": "report", "identity": None}))
    with OutputFolder(out, "report", {"name": "paper"}) as folder:
        assert folder.previous == [] and folder.user_files() == []


def test_a_lock_that_cannot_be_opened_names_the_folder(tmp_path):
    out = tmp_path / "out"
    (out / LOCK).mkdir(parents=True)  # something of that name that is no file (as a read-only folder would refuse)
    with pytest.raises(OSError) as err:
        OutputFolder(out, "report").open()
    assert err.value.errno == errno.EISDIR
    assert err.value.strerror == f"cannot write to {str(out)!r}: {os.strerror(errno.EISDIR)}"


def test_a_legacy_folder_s_files_are_listed_from_the_folder_itself(tmp_path):
    """The rule of a folder written before manifests lists its files by looking into it (a report's figures)."""
    legacy = tmp_path / "legacy"
    (legacy / "figures").mkdir(parents=True)
    for name in ("summary.json", "figures/a.png", "figures/b.png"):
        (legacy / name).write_text("{}")
    rules = {
        "report": (
            "summary.json",
            lambda p: ["summary.json"] + sorted(f"figures/{q.name}" for q in (p / "figures").iterdir()),
            lambda p: None,
        )
    }
    with OutputFolder(legacy, "report", legacy=rules) as folder:
        assert folder.previous == ["summary.json", "figures/a.png", "figures/b.png"]


def test_a_lock_replaced_while_taken_is_taken_again(tmp_path, monkeypatch):
    """Another run's close() removes the lock file between this run's open and its check of it: this run
    must not keep a lock on the removed file (a third run would make a new one and hold the folder too), so it
    opens the file again."""
    import workspace.runs.folder as folder_module

    out = tmp_path / "out"
    out.mkdir()
    real_stat, removed = os.stat, []

    def stat(path, *args, **kwargs):
        if str(path) == str(out / LOCK) and not removed:
            removed.append(path)
            os.unlink(path)  # as the holder's close() does
        return real_stat(path, *args, **kwargs)

    monkeypatch.setattr(folder_module.os, "stat", stat)
    with OutputFolder(out, "report"):
        assert removed and (out / LOCK).exists()
        with pytest.raises(FolderBusyError):  # the lock held is the one at the path
            OutputFolder(out, "report").open()


def test_files_of_ours_removed_during_the_run_are_no_fault(tmp_path):
    out = tmp_path / "out"
    with OutputFolder(out, "report", {"name": "paper"}):
        (out / MANIFEST).unlink()  # a user tidying up while the run goes on
        (out / LOCK).unlink()
    assert not out.exists()  # made by this run and left empty: removed
