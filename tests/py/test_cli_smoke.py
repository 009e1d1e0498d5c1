"""The CLI runs as a user runs it: through the console entry point, in a subprocess."""

import subprocess
import sys

from freefloat import __version__


def test_version_through_subprocess():
    out = subprocess.run([sys.executable, "-m", "freefloat", "--version"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"freefloat {__version__}"


def test_unknown_command_is_a_usage_error():
    out = subprocess.run([sys.executable, "-m", "freefloat", "no-such-command"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert "invalid choice" in out.stderr


def test_help_describes_the_tool_and_its_commands():
    out = subprocess.run([sys.executable, "-m", "freefloat", "--help"],
                         capture_output=True, text=True, check=True).stdout
    assert "free-floating space robot" in out  # the package's summary, not cli.py's docstring
    assert "run one variant of an SSP archive" in out and "table4" in out
