"""What tests and evaluation code need of gaitfit.batch beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private modules."""
from gaitfit.batch._options import runner_settings as runner_settings
from gaitfit.batch._progress import Progress as Progress
from gaitfit.batch._progress import format_eta as format_eta
from gaitfit.batch._worker import PROFILE_FILE as PROFILE_FILE
from gaitfit.batch._worker import RESULT_FILE as RESULT_FILE
from gaitfit.batch._worker import finished_row as finished_row
from gaitfit.batch._worker import runner_dir as runner_dir

__all__ = [
    "runner_settings",
    "Progress",
    "format_eta",
    "PROFILE_FILE",
    "RESULT_FILE",
    "finished_row",
    "runner_dir",
]
