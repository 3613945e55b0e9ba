"""A manifest row's fit options: FitSettings, plus the law forms it leaves to each runner's data.

`law_form = "auto"` and `timing_form = "auto"` mean what `gaitfit fit --law-form auto` /
`--timing-form auto` mean: eq 1's form by information criterion over the registered forms
(gaitfit.fit.fit_law_forms), eq 3-4's by the lack-of-fit test of the runner's own trials
(gaitfit.fit._lack_of_fit). Runners of one batch may then end with different forms;
`gaitfit defaults` says which and asks for the population's forms.
"""
from __future__ import annotations

AUTO = "auto"
AUTO_KEYS = ("law_form", "timing_form")


def runner_settings(row):
    """(FitSettings, the keys of AUTO_KEYS set to "auto") of a manifest row."""
    from gaitfit.errors import InputError
    from gaitfit.fit import settings_from_dict
    opts, where = dict(row.options), f"runner {row.name}: options"
    auto = tuple(k for k in AUTO_KEYS if opts.get(k) == AUTO)
    try:
        settings = settings_from_dict({k: v for k, v in opts.items() if k not in auto}, where=where)
    except InputError as exc:                 # a bad value: say whose
        raise InputError(str(exc) if str(exc).startswith(where) else f"{where}: {exc}") from None
    return settings, auto


def fit_with_auto_forms(trials, settings, auto: tuple):
    """(FitResult, extra fit entries for the profile: the form choices made)."""
    from dataclasses import replace

    from gaitfit.fit import fit, fit_law_forms
    extra = {}
    if "timing_form" in auto:
        from gaitfit.fit._lack_of_fit import timing_form_by_lack_of_fit
        form, test = timing_form_by_lack_of_fit(trials)
        settings, extra["timing_form_choice"] = replace(settings, timing_form=form), test.to_dict()
    if "law_form" not in auto:
        return fit(trials, settings), extra
    result, extra["law_form_comparison"] = fit_law_forms(trials, settings)
    return result, extra
