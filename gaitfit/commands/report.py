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
    from gaitfit.atomic import atomic_folder
    from gaitfit.plots.report import FIGURES, write_report
    profile = load_profile(args.profile)
    if not profile.fit.get("report"):
        from gaitfit.errors import InputError
        raise InputError(f"{args.profile}: profile {profile.name!r} has no fit report data (fit['report']): "
                         f"it was not written by `gaitfit fit` (refit with gaitfit fit to get a report)")
    with atomic_folder(args.out) as tmp:          # the folder whole or not at all: no mix of two reports
        write_report(profile, tmp)
    print(f"report -> {args.out}: {', '.join(FIGURES)}, summary.txt")
    return 0
