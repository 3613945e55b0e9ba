"""A manifest row's fit options: FitSettings, plus the law forms it leaves to each runner's data
(fitted by gaitfit.fit.fit_choosing_forms).

`law_form = "auto"` and `timing_form = "auto"` mean what `gaitfit fit --law-form auto` /
`--timing-form auto` mean: eq 1's form by information criterion over the registered forms
(gaitfit.fit.fit_law_forms), eq 3-4's by the lack-of-fit test of the runner's own trials
(gaitfit.fit._lack_of_fit). Runners of one batch may then end with different forms;
`gaitfit defaults` says which and asks for the population's forms.
"""
from __future__ import annotations
from gaitfit.errors import InputError


def runner_settings(row):
    """(FitSettings, the keys of AUTO_FORM_KEYS set to "auto") of a manifest row."""
    from gaitfit.fit import settings_from_dict
    from gaitfit.fit import AUTO_FORM, AUTO_FORM_KEYS
    opts, where = dict(row.options), f"runner {row.name}: options"
    auto = tuple(k for k in AUTO_FORM_KEYS if opts.get(k) == AUTO_FORM)
    try:
        settings = settings_from_dict({k: v for k, v in opts.items() if k not in auto}, where=where)
    except InputError as exc:                 # a bad value: say whose
        raise InputError(str(exc) if str(exc).startswith(where) else f"{where}: {exc}") from None
    return settings, auto
