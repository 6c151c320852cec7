"""A results.sqlite that is not this store's, or not a file, or reaches outside ``--out``:
exit 2 with one line naming the file, the file left as it was; failed or killed runs leave no
results.sqlite behind."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tests.helpers.exp_toy import toy

from vastpath.cli import main
from vastpath.errors import InputError
from vastpath.runs import run_campaign
from vastpath.runs.executors import SerialExecutor
from vastpath.runs.store import FILENAME, ResultStore

ROOT = Path(__file__).parents[2]  # tests.helpers is importable from here


def vastpath(monkeypatch, capsys, *args: str) -> tuple[int, str]:
    """Exit status and stderr of ``vastpath ARGS`` run in this process."""
    monkeypatch.setattr(sys, "argv", ["vastpath", *args])
    capsys.readouterr()
    try:
        main()
        code = 0
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    return code, capsys.readouterr().err


def snapshot(folder: Path) -> dict[str, bytes | str]:
    """Every entry under ``folder`` (hidden ones too): file bytes, link target or 'dir'."""
    out: dict[str, bytes | str] = {}
    for p in sorted(folder.rglob("*")):
        key = str(p.relative_to(folder))
        if p.is_symlink():
            out[key] = "->" + os.readlink(p)
        elif p.is_dir():
            out[key] = "dir"
        elif p.is_file():
            out[key] = p.read_bytes()
        else:
            out[key] = "special"
    return out


def good_db(path: Path) -> None:
    run_campaign(toy(), toy().settings(runs=1), path.parent, SerialExecutor(), progress=False)
    assert path.name == FILENAME and path.exists()


def make_garbage(out: Path, outside: Path) -> None:
    (out / FILENAME).write_bytes(b"\x00garbage not sqlite" * 64)


def make_text(out: Path, outside: Path) -> None:
    (out / FILENAME).write_text("run,final\na,1\n")


def make_folder(out: Path, outside: Path) -> None:
    (out / FILENAME).mkdir()


def make_link_out(out: Path, outside: Path) -> None:
    good_db(outside / FILENAME)
    (out / FILENAME).symlink_to(outside / FILENAME)


def make_link_out_dir(out: Path, outside: Path) -> None:
    (out / FILENAME).symlink_to(outside)


def make_dangling(out: Path, outside: Path) -> None:
    (out / FILENAME).symlink_to(out / "gone.sqlite")


def make_link_devnull(out: Path, outside: Path) -> None:
    (out / FILENAME).symlink_to("/dev/null")


def make_fifo(out: Path, outside: Path) -> None:
    os.mkfifo(out / FILENAME)


def make_wal_link(out: Path, outside: Path) -> None:
    (outside / "wal").write_bytes(b"")
    (out / (FILENAME + "-wal")).symlink_to(outside / "wal")


def make_shm_folder(out: Path, outside: Path) -> None:
    (out / (FILENAME + "-shm")).mkdir()


def make_foreign_db(out: Path, outside: Path) -> None:
    with sqlite3.connect(out / FILENAME) as db:
        db.execute("CREATE TABLE users (name TEXT)")
    db.close()


def make_other_columns(out: Path, outside: Path) -> None:
    with sqlite3.connect(out / FILENAME) as db:
        db.execute("CREATE TABLE runs (id INTEGER, value REAL)")
    db.close()


def make_truncated(out: Path, outside: Path) -> None:
    good_db(outside / FILENAME)
    (out / FILENAME).write_bytes((outside / FILENAME).read_bytes()[:100])


BAD = [
    make_garbage, make_text, make_folder, make_link_out, make_link_out_dir, make_dangling,
    make_link_devnull, make_fifo, make_wal_link, make_shm_folder, make_foreign_db,
    make_other_columns, make_truncated,
]  # fmt: skip


@pytest.mark.parametrize("make", BAD, ids=[f.__name__[5:] for f in BAD])
def test_a_bad_results_file_is_one_line_and_left_as_it_was(tmp_path, monkeypatch, capsys, make):
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    make(out, outside)
    before, before_outside = snapshot(out), snapshot(outside)
    args = ("experiment", "table4", "--runs", "1", "--iters", "2", "--executor", "serial")
    code, err = vastpath(monkeypatch, capsys, *args, "--out", str(out))
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert FILENAME in lines[0] and str(out) in lines[0]
    assert snapshot(out) == before  # nothing new or changed, no temporary left
    assert snapshot(outside) == before_outside  # nothing reached outside --out


def test_a_symlink_inside_the_folder_is_followed(tmp_path):
    out = tmp_path / "out"
    (out / "keep").mkdir(parents=True)
    good_db(out / "keep" / FILENAME)
    (out / FILENAME).symlink_to(Path("keep") / FILENAME)
    exp = toy()
    with ResultStore(out, exp.namespace, exp.settings(runs=1)) as store:
        assert store.done_keys() == {"group=a/index=0", "group=b/index=0"}


def test_an_empty_file_from_an_older_version_is_used(tmp_path):
    (tmp_path / FILENAME).write_bytes(b"")
    good_db(tmp_path / FILENAME)
    exp = toy()
    with ResultStore(tmp_path, exp.namespace, exp.settings(runs=1)) as store:
        assert len(store.done_keys()) == 2


def test_a_failed_first_run_leaves_no_results_file_and_no_folder(tmp_path):
    exp = toy()

    def fail(spec, settings, seed):
        raise RuntimeError("the run failed")

    broken = type(exp)(**{**exp.__dict__, "execute": fail})
    with pytest.raises(RuntimeError):
        run_campaign(broken, exp.settings(runs=2), tmp_path / "out", SerialExecutor(), False)
    assert not (tmp_path / "out").exists()
    (tmp_path / "out").mkdir()
    with pytest.raises(RuntimeError):
        run_campaign(broken, exp.settings(runs=2), tmp_path / "out", SerialExecutor(), False)
    assert snapshot(tmp_path / "out") == {}


def test_a_run_killed_before_its_first_result_leaves_no_results_file(tmp_path):
    out, log = tmp_path / "out", tmp_path / "log"
    out.mkdir()
    code = (
        "import sys\nfrom tests.helpers import exp_toy\n"
        "from vastpath.runs import run_campaign\n"
        "from vastpath.runs.executors import SerialExecutor\n"
        "exp = exp_toy.toy(log=sys.argv[2], sleep=60)\n"
        "run_campaign(exp, exp.settings(runs=1), sys.argv[1], SerialExecutor(), False)\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.Popen([sys.executable, "-c", code, str(out), str(log)], env=env)
    try:
        deadline = time.monotonic() + 60
        while not log.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        assert log.exists(), "the run never started"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert snapshot(out) == {}


def test_store_errors_name_the_file(tmp_path):
    make_garbage(tmp_path, tmp_path)
    exp = toy()
    with pytest.raises(InputError) as info:
        ResultStore(tmp_path, exp.namespace, exp.settings())
    assert info.value.field == str(tmp_path / FILENAME)
    assert "not a database" in info.value.problem
