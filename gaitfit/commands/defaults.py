"""gaitfit defaults: population default laws from a batch's results (empirical Bayes on body size and sex).

RESULTS is a `gaitfit batch` output folder (or its results.parquet / results.csv). Every
runner whose fit finished contributes its trials' measured mean durations, its height (the
manifest's, else its fitted skeleton's), leg length and sex. The output is a profile the
runtime loads like any other, for the body given by --height/--sex (default: the cohort's
median height, sex unknown); its `fit.population` holds the model to make others.

The model is fitted in the law forms the runners were fitted with (profile `laws.*.form`),
and the default profile stores those forms by name. Runners fitted with different forms are
refused, naming them, unless --law-form / --timing-form name the forms for the population:
the model refits every runner's measured durations in those forms (the durations do not
depend on the form a runner was fitted with).
"""
from __future__ import annotations

from pathlib import Path

from gaitfit.errors import InputError

HELP = "population default laws from batch results: a default profile, leave-one-runner-out table and figure"


def add_arguments(p):
    from gaitfit.checks import number_in
    from gaitfit.io.profile_checks import STATURE_M
    p.add_argument("results", help="a `gaitfit batch` output folder, or its results.parquet / results.csv")
    p.add_argument("--out", required=True, help="default profile to write (JSON, the runtime's profile format)")
    p.add_argument("--height", type=number_in(*STATURE_M, unit="m"),
                   help="height in m of the body the default is for (default: cohort median)")
    p.add_argument("--sex", choices=("F", "M"), help="sex of that body (default: unknown, the cohort's mix)")
    p.add_argument("--report", help="folder for population.png and validation.json")
    p.add_argument("--no-validation", action="store_true", help="skip the leave-one-runner-out table (slow for big cohorts)")
    p.add_argument("--law-form", help="eq 1's form for the population (default: the runners' own)")
    p.add_argument("--timing-form", help="eq 3-4's forms for the population, NAME or SUPPORT+FLIGHT "
                                         "(default: the runners' own)")


def _table_path(results: str) -> Path:
    p = Path(results)
    if p.is_dir():
        p = p / "results.parquet" if (p / "results.parquet").is_file() else p / "results.csv"
    if not p.is_file():
        raise InputError(f"{results}: no results.parquet or results.csv (run `gaitfit batch` first)")
    return p


def load_runner_data(results: str):
    """RunnerData of every finished runner, the normalisation they share, the table, and each
    runner's law forms (runner -> role -> form name)."""
    import numpy as np

    from gaitfit.batch import read_table
    from gaitfit.batch import USABLE_STATUSES
    from gaitfit.io.profile_file import load_profile
    from gaitfit.population import RunnerData
    table = _table_path(results)
    runners, norms, forms = [], {}, {}
    for row in read_table(table):
        if row.get("status") not in USABLE_STATUSES or not row.get("profile"):
            continue
        prof = load_profile(table.parent / row["profile"])
        meas = [t["measured"] for t in prof.fit.get("trials", [])]
        g = lambda k: np.array([np.nan if m.get(k) is None else m[k] for m in meas], float)
        body = prof.fit.get("body", {})
        height = row.get("height_m") or body.get("height_m")
        runners.append(RunnerData(row["runner"], float(height), body.get("leg_length_m"), row.get("sex") or None,
                                  g("speed_mps"), g("cycle_time_s"), g("support_time_s"), g("flight_time_s")))
        norms.setdefault(prof.laws.normalization, []).append(row["runner"])
        forms[row["runner"]] = prof.laws.form_names()
    if len(runners) < 3:
        raise InputError(f"{table}: {len(runners)} finished runners; population defaults need at least 3")
    if len(norms) != 1:
        raise InputError(f"{table}: runners were fitted in different normalisations ({_groups(norms)}); use one")
    return runners, next(iter(norms)), table, forms


def _groups(groups: dict) -> str:
    return "; ".join(f"{k} ({', '.join(v)})" for k, v in groups.items())


def _form_list(forms: dict) -> str:
    return ", ".join(f"{role} {name}" for role, name in forms.items())


def chosen_forms(law_form: str | None, timing_form: str | None) -> dict:
    """role -> form name that --law-form / --timing-form name (FitSettings' syntax)."""
    from gaitfit.fit import stride_forms, timing_form_classes
    chosen = {}
    if law_form is not None:
        if law_form not in stride_forms():
            raise InputError(f"--law-form {law_form!r}; expected one of {sorted(stride_forms())}")
        chosen["stride"] = law_form
    if timing_form is not None:
        try:
            support, flight = timing_form_classes(timing_form)
        except InputError as exc:          # its message speaks of the fit setting: name the option
            raise InputError(str(exc).replace("fit settings: timing_form =", "--timing-form", 1)) from None
        chosen |= {"support": support.name, "flight": flight.name}
    return chosen


def population_forms(runner_forms: dict, chosen: dict, table) -> dict:
    """role -> form name of the population model: the chosen one, else the one every runner was fitted with."""
    from gaitfit.model.laws import LAW_ROLES
    out, mixed = {}, []
    for role in LAW_ROLES:
        groups: dict = {}
        for runner, forms in runner_forms.items():
            groups.setdefault(forms[role], []).append(runner)
        if role in chosen or len(groups) == 1:
            out[role] = chosen.get(role) or next(iter(groups))
        else:
            mixed.append(f"{role}: {_groups(groups)}")
    if mixed:
        raise InputError(f"{table}: runners were fitted with different law forms ({' | '.join(mixed)}); fit them "
                         f"with one set of forms, or name the population's with --law-form / --timing-form")
    from gaitfit.population import check_linear_forms
    for role in out:
        try:
            check_linear_forms({role: out[role]})
        except InputError as exc:
            whose = "named by the option" if role in chosen else f"all {len(runner_forms)} runners were fitted with it"
            raise InputError(f"{table}: {exc} ({whose})") from None
    return out


def default_profile_for(model, runners, height_m, sex, extra: dict):
    from gaitfit.fit import json_safe
    from gaitfit.model.motion import default_profile
    from gaitfit.model.profile import RunnerProfile
    from gaitfit.model.skeleton import skeleton_from_height
    skeleton = skeleton_from_height(height_m)
    laws = model.laws(model.theta(height_m, sex))
    fit = {"status": "ok", "kind": "population defaults", "population": model.to_dict(),
           "body": {"height_m": height_m, "sex": sex or "unknown", "leg_length_m": float(skeleton.leg_length_m)},
           **extra}
    return RunnerProfile(laws, skeleton, default_profile(skeleton), name="population default", fit=json_safe(fit))


def support_notes(runners, height_m, sex) -> list[str]:
    """Where the asked body lies outside what the cohort supports."""
    heights = [r.height_m for r in runners]
    notes = []
    if not min(heights) <= height_m <= max(heights):
        notes.append(f"height {height_m:.2f} m is outside the cohort's {min(heights):.2f}-{max(heights):.2f} m: "
                     f"the default extrapolates")
    n_sex = sum(r.sex == sex for r in runners)
    if sex and n_sex < 3:
        notes.append(f"only {n_sex} runner(s) of sex {sex} in the cohort: the sex effect leans on its prior")
    return notes


def run(args) -> int:
    import json

    import numpy as np

    from gaitfit.provenance import provenance_inputs
    from gaitfit.fit import json_safe
    from gaitfit.atomic import write_atomic
    from gaitfit.io.profile_checks import validate_profile
    from gaitfit.io.profile_file import save_profile
    from gaitfit.atomic import FOLDER, check_outputs
    from gaitfit.population import fit_population, leave_one_out

    check_outputs(args, out=(".json",), report=FOLDER)
    runners, norm, table, runner_forms = load_runner_data(args.results)
    forms = population_forms(runner_forms, chosen_forms(args.law_form, args.timing_form), table)
    model = fit_population(runners, norm, forms=forms)
    height = args.height or float(np.median([r.height_m for r in runners]))
    extra = {"support_notes": support_notes(runners, height, args.sex)}
    if not args.no_validation:
        loo = leave_one_out(runners, norm, forms)
        extra["leave_one_out"] = {k: loo[k] for k in ("defaults", "paper", "paper_over_defaults")}
    profile = default_profile_for(model, runners, height, args.sex, extra)
    profile = type(profile)(profile.laws, profile.skeleton, profile.profile, name=profile.name, fit=profile.fit,
                            provenance=json_safe({"inputs": provenance_inputs([table]), "n_runners": len(runners)}))
    validate_profile(profile, args.out)       # refused here, not later by every reader (the file is not written)
    out = save_profile(args.out, profile)
    print(f"population defaults from {len(runners)} runners ({norm} normalisation; {_form_list(forms)}) -> {out}")
    for note in extra["support_notes"]:
        print(f"  note: {note}")
    if "leave_one_out" in extra:
        d, p = extra["leave_one_out"]["defaults"], extra["leave_one_out"]["paper"]
        print(f"  leave-one-runner-out cycle-time error, body size alone: median {100 * d['median']:.2f} % "
              f"(p90 {100 * d['p90']:.2f} %); paper's laws {100 * p['median']:.1f} % "
              f"({extra['leave_one_out']['paper_over_defaults']:.1f}x larger)")
    if args.report:
        from gaitfit.population.figure import write_population_figure
        write_population_figure(Path(args.report) / "population.png", model, runners, height_m=height, sex=args.sex)
        write_atomic(Path(args.report) / "validation.json", json.dumps(json_safe(extra), indent=2) + "\n")
    return 0
