"""``vastpath --help`` loads the command-line layer only: the scientific stack and the
scenario models are imported by the command that runs."""

import subprocess
import sys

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
