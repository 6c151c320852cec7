"""``vastpath --help`` loads the command-line layer only: the scientific stack and the
scenario models are imported by the command that runs."""

import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("numpy", "pydantic", "scipy", "xarray", "numba", "matplotlib", "plotly", "pandas")


def test_the_cli_and_its_help_import_no_scientific_package():
    probe = (
        "import sys, vastpath.cli\n"
        "from typer.testing import CliRunner\n"
        "assert CliRunner().invoke(vastpath.cli.app, ['--help']).exit_code == 0\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))\n"
        "print(' '.join(m for m in sys.modules if m.startswith('vastpath.scenario')))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True)
    top, scenario = out.stdout.splitlines()
    assert not set(HEAVY) & set(top.split()), top
    assert scenario == ""


def test_a_command_still_imports_what_it_needs():
    probe = (
        "import sys, vastpath.cli\n"
        "from typer.testing import CliRunner\n"
        "r = CliRunner().invoke(vastpath.cli.app, ['scenario', 'show', 'paper'])\n"
        "assert r.exit_code == 0 and 'resolution_km' in r.output, r.output\n"
        "print('vastpath.scenario' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "True"


_BLAS_PROBE = (
    "import os, sys\n"
    "from vastpath.cli import main\n"
    "sys.argv = ['vastpath', '--help']\n"
    "try:\n"
    "    main()\n"
    "except SystemExit:\n"
    "    pass\n"
    "import numpy\n"  # numpy's OpenBLAS starts its threads now, as in a command
    "print(os.environ['OPENBLAS_NUM_THREADS'], len(os.listdir('/proc/self/task')))\n"
)


@pytest.mark.skipif(
    not Path("/proc/self/task").is_dir() or (os.cpu_count() or 1) < 2,
    reason="counts the threads of a Linux process on two cores or more",
)
def test_a_command_runs_one_blas_thread_unless_the_user_sets_them():
    def run(**env: str) -> list[str]:
        base = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
        cmd = [sys.executable, "-c", _BLAS_PROBE]
        out = subprocess.run(cmd, env={**base, **env}, check=True, capture_output=True, text=True)
        return out.stdout.split()[-2:]

    assert run() == ["1", "1"]  # no OpenBLAS worker thread
    variable, threads = run(OPENBLAS_NUM_THREADS="2")
    assert variable == "2" and int(threads) == 2  # the user's choice is kept


def test_the_collector_waits_for_the_imports_then_runs_as_before():
    from vastpath.cli import IMPORT_GC_THRESHOLD, command_environment, imported

    before = gc.get_threshold()
    try:
        command_environment()
        command_environment()  # twice: the thresholds to restore are still Python's
        assert gc.get_threshold() == IMPORT_GC_THRESHOLD
        imported()
        assert gc.get_threshold() == before
        imported()  # without command_environment: the thresholds are left as they are
        assert gc.get_threshold() == before
    finally:
        gc.set_threshold(*before)
        gc.unfreeze()


_PLAN_PROBE = (
    "import gc, sys\n"
    "from vastpath.cli import main\n"
    "out = sys.argv[1]\n"
    "sys.argv = ['vastpath', '-q', 'plan', '--iterations', '2', '--no-figures', '--out', out]\n"
    "try:\n"
    "    main()\n"
    "except SystemExit as done:\n"
    "    assert done.code in (0, None), done.code\n"
    "print(*gc.get_threshold())\n"
)


def test_a_plan_collects_at_python_s_thresholds_once_imported(tmp_path):
    cmd = [sys.executable, "-c", _PLAN_PROBE, str(tmp_path / "out")]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    assert out.stdout.split()[-3:] == [str(t) for t in gc.get_threshold()]
