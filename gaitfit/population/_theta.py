"""A runner's eq 1-4 coefficients as one flat vector theta, for any law forms (gaitfit.model.laws).

theta holds every role's coefficients in the form's unconstrained coordinates (the fit's:
log a, not a), roles in LAW_ROLES order, each form's fields in field order; their names are
GaitLaws.internal_names() (log_a, b, c1, c0, d1, d0 for the paper's forms). The forms are
`forms`: role -> form class, as FitSettings.law_forms() gives them; files store them by name
(role -> gaitfit.model.laws.LAW_FORMS name). Nothing here knows how many coefficients a form has:
each form's fields say it.
"""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.laws import LAW_FORMS, LAW_ROLES, GaitLaws, accepts


def law_forms(forms=None) -> dict:
    """role -> form class from None (the paper's forms: GaitLaws' defaults), classes or names."""
    base = {r: type(f) for r, f in GaitLaws().forms().items()}
    return {**base, **{r: _form_class(r, f) for r, f in (forms or {}).items()}}


def _form_class(role: str, form):
    cls = form if isinstance(form, type) else LAW_FORMS.get(form)
    if role not in LAW_ROLES or cls is None or not accepts(role, cls):
        known = sorted(k for k, c in LAW_FORMS.items() if accepts(role, c))
        raise InputError(f"law form {role} = {getattr(form, 'name', form)!r}; expected one of {known}")
    return cls


def form_names(forms) -> dict:
    """role -> form name (what files store)."""
    return {r: c.name for r, c in law_forms(forms).items()}


def theta_names(forms=None) -> list[str]:
    return GaitLaws.at_prior(law_forms(forms)).internal_names()


def role_slices(forms=None) -> dict:
    """role -> slice of theta holding that role's coefficients (empty for a form without any)."""
    out, i = {}, 0
    for r, cls in law_forms(forms).items():
        n = len(cls.field_names())
        out[r], i = slice(i, i + n), i + n
    return out


def theta_to_laws(theta, normalization: str, forms=None) -> GaitLaws:
    """GaitLaws of the given forms from theta (NumPy or JAX, traced or not)."""
    forms = law_forms(forms)
    made = {r: forms[r](*(theta[i] for i in range(s.start, s.stop))).constrain() for r, s in role_slices(forms).items()}
    return GaitLaws(**made, normalization=normalization)


def laws_to_theta(laws: GaitLaws) -> np.ndarray:
    return np.array([float(v) for f in laws.unconstrain().forms().values() for v in f.coefficients().values()])


def _flat(laws: GaitLaws) -> np.ndarray:
    return np.array([float(v) for f in laws.forms().values() for v in f.coefficients().values()])


def prior_theta(forms=None, law_prior_sd: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(mean, SD) of each form's own prior in theta's coordinates; law_prior_sd by coefficient name
    (a, b, c1, ...) replaces a form's SD, as FitSettings.law_prior_sd does in the full fit."""
    mean, sd = GaitLaws.at_prior(law_forms(forms)).prior(law_prior_sd)
    return _flat(mean), _flat(sd)


def paper_theta() -> np.ndarray:
    """theta of the paper's forms at the paper's coefficients (their prior mean)."""
    return prior_theta()[0]


def prior_weights(law_prior_sd: dict | None, forms=None) -> np.ndarray:
    """1/SD of each entry of theta (the forms' prior, SDs by name from law_prior_sd); zeros for no prior."""
    if not law_prior_sd:
        return np.zeros(len(theta_names(forms)))
    return 1.0 / prior_theta(forms, law_prior_sd)[1]
