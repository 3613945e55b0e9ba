"""`import gaitfit` and `gaitfit --help` must stay light: no cv2, matplotlib or hid."""
import subprocess
import sys


def test_import_gaitfit_leaves_heavy_modules_out():
    code = ("import sys, gaitfit, gaitfit.cli; gaitfit.cli.build_parser(); "
            "print(sorted(m for m in ('cv2', 'matplotlib', 'hid', 'jax') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
