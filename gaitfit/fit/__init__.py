"""Personalised fit: least squares of the differentiable gait chain to marker tracks, events and pulses.

`fit(trials, settings) -> FitResult` (status, laws with 95% intervals, skeleton, profiles,
per-trial predictions, marker RMSE); `result_to_profile(result)` gives the RunnerProfile.
"""
from gaitfit.model.trial import Trial as Trial
from gaitfit.fit._data import TrialData as TrialData
from gaitfit.model.trial import events_from_gait_events as events_from_gait_events
from gaitfit.fit._data import trial_data as trial_data
from gaitfit.fit._fit import fit as fit
from gaitfit.fit._result import FitResult as FitResult
from gaitfit.fit._select import fit_choosing_forms as fit_choosing_forms
from gaitfit.fit._select import fit_law_forms as fit_law_forms
from gaitfit.fit._select import information_criteria as information_criteria
from gaitfit.fit._settings import FitSettings as FitSettings
from gaitfit.fit._settings import settings_from_dict as settings_from_dict
from gaitfit.fit._status import FitStatus as FitStatus
from gaitfit.fit._data import flights as flights
from gaitfit.fit._data import strides as strides
from gaitfit.fit._data import supports as supports
from gaitfit.fit._profile import fit_json as fit_json
from gaitfit.fit._profile import json_safe as json_safe
from gaitfit.fit._profile import result_to_profile as result_to_profile
from gaitfit.fit._select import AUTO_FORM as AUTO_FORM
from gaitfit.fit._select import AUTO_FORM_KEYS as AUTO_FORM_KEYS
from gaitfit.fit._settings import stride_forms as stride_forms
from gaitfit.fit._settings import timing_form_classes as timing_form_classes
from gaitfit.fit._sides import fit_choosing_sides as fit_choosing_sides
from gaitfit.fit._sides import side_report as side_report
