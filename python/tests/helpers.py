"""Shared pieces of the python-label tests (issue 16): the sert binary and source folder that
ctest passes in, running the CLI, and reading its CSV files."""

import csv
import os
import subprocess
import tempfile
import unittest

try:
    import sert  # noqa: F401  (built only where python3-dev and pybind11-dev are installed)
    HAVE_SERT = True
except ImportError:
    # ctest registers these tests only where the module is built, and says so: there a
    # failed import is a failure, not a skip.
    if os.environ.get("SERT_REQUIRE_MODULE") == "1":
        raise
    HAVE_SERT = False

SERT_BIN = os.environ.get("SERT_BIN", "")
SOURCE_DIR = os.environ.get("SERT_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
PAPER_SMALL_RUN = os.path.join(SOURCE_DIR, "models", "paper-small")

needs_module = unittest.skipUnless(HAVE_SERT, "the sert module was not built (PYTHONPATH?)")
needs_cli = unittest.skipUnless(SERT_BIN and os.path.exists(SERT_BIN),
                                "SERT_BIN does not name the sert binary")


def run_cli(*args):
    """Runs `sert ARGS`; returns (exit code, stdout, stderr)."""
    p = subprocess.run([SERT_BIN, *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The one-line message `sert ARGS` fails with (after "sert: error: ")."""
    code, _, err = run_cli(*args)
    assert code == 2, (code, err)
    line = err.strip().splitlines()[-1]
    assert line.startswith("sert: error: "), line
    return line[len("sert: error: "):]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()
