"""``vastpath ARGS...`` in this process, in typer's ``CliRunner`` isolation (stdout and stderr
captured apart), through the real entry point ``vastpath.cli.main``: its error handling gives
exit status 2 and the one ``error:`` line (``CliRunner().invoke(app, ...)`` would bypass it)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from vastpath.cli import main


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run ``vastpath *args`` (in ``cwd`` when given); the exit status and the captured
    stdout / stderr as a ``CompletedProcess``."""
    argv, sigterm = sys.argv, signal.getsignal(signal.SIGTERM)
    with contextlib.chdir(cwd or os.getcwd()), CliRunner().isolation() as (out, err, _):
        sys.argv = ["vastpath", *args]
        try:
            main()
            code = 0
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
        finally:
            sys.argv = argv
            signal.signal(signal.SIGTERM, sigterm)
        stdout, stderr = out.getvalue().decode(), err.getvalue().decode()
    return subprocess.CompletedProcess(list(args), code, stdout, stderr)


def one_line(proc: subprocess.CompletedProcess, *names: str, code: int = 2, start: str = "") -> str:
    """Check exit ``code`` and exactly one stderr line, starting with ``start`` and holding
    each of ``names`` literally, without a traceback; the line."""
    assert proc.returncode == code, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert lines[0].startswith(start), lines[0]
    for name in names:
        assert name in lines[0], (name, lines[0])
    return lines[0]
