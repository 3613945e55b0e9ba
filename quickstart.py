#!/usr/bin/env python3
"""Set up gaitfit in a local virtual environment and run the demo or the tests.

    python3 quickstart.py demo      # set up, then `gaitfit demo` on the embedded sample
    python3 quickstart.py test      # set up, then the whole test suite

Only the Python standard library is used here, so this runs on a fresh machine with
Python 3.11+. The environment lives in .venv/ beside this file and is reinstalled only
when pyproject.toml changes.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
STAMP = VENV / ".quickstart-stamp"


def _venv_python() -> Path:
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def _setup() -> Path:
    if sys.version_info < (3, 11):
        sys.exit(f"gaitfit needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    want = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    py = _venv_python()
    if py.exists() and STAMP.exists() and STAMP.read_text() == want:
        return py
    if not py.exists():
        print("quickstart: creating .venv", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    print("quickstart: installing gaitfit and its test tools into .venv", flush=True)
    pip = [str(py), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["-e", f"{ROOT}[test]"], check=True)
    STAMP.write_text(want)
    return py


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in ("demo", "test"):
        print(__doc__)
        return 2
    py = _setup()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    if argv[0] == "demo":
        cmd = [str(py), "-m", "gaitfit", "demo", *argv[1:]]
    else:
        cmd = [str(py), "-m", "pytest", "-n", "2", "--dist", "loadfile", *argv[1:]]
    return subprocess.run(cmd, cwd=ROOT, env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
