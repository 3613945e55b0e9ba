"""gaitfit report: figures and a text summary of a fitted profile."""
from __future__ import annotations

HELP = "write the fit report (figures + summary.txt) of a profile file"


def add_arguments(p):
    p.add_argument("profile", help="profile file written by gaitfit fit")
    p.add_argument("--out", required=True, help="output folder")


def run(args) -> int:
    from gaitfit.atomic import FOLDER, check_outputs
    from gaitfit.io.profile_file import load_profile
    check_outputs(args, out=FOLDER)
    from gaitfit.plots.report import FIGURES, write_report
    out = write_report(load_profile(args.profile), args.out)
    print(f"report -> {out}: {', '.join(FIGURES)}, summary.txt")
    return 0
