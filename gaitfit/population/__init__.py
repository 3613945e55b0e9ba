"""Many runners' laws: vmapped law-only fits from events, and empirical-Bayes population defaults.

Both work for any of gaitfit.model.laws' forms: a runner's coefficients are one vector theta laid
out by its forms (gaitfit.population._theta). Pure computation (JAX and NumPy); `gaitfit
defaults` is the command, and the figure is gaitfit.population.figure (imports matplotlib
when called).
"""
from gaitfit.population._durations import TrialDurations as TrialDurations
from gaitfit.population._durations import stack_law_data as stack_law_data
from gaitfit.population._durations import trial_durations as trial_durations
from gaitfit.population._evaluate import leave_one_out as leave_one_out
from gaitfit.population._evaluate import one_trial as one_trial
from gaitfit.population._evaluate import predict_timing as predict_timing
from gaitfit.population._lawfit import LawData as LawData
from gaitfit.population._lawfit import fit_laws_batch as fit_laws_batch
from gaitfit.population._model import PopulationModel as PopulationModel
from gaitfit.population._model import RunnerData as RunnerData
from gaitfit.population._model import fit_population as fit_population
from gaitfit.population._model import shrunken_theta as shrunken_theta
from gaitfit.population._theta import form_names as form_names
from gaitfit.population._theta import law_forms as law_forms
from gaitfit.population._theta import laws_to_theta as laws_to_theta
from gaitfit.population._theta import paper_theta as paper_theta
from gaitfit.population._theta import prior_theta as prior_theta
from gaitfit.population._theta import prior_weights as prior_weights
from gaitfit.population._theta import theta_names as theta_names
from gaitfit.population._theta import theta_to_laws as theta_to_laws
from gaitfit.population._design import check_linear_forms as check_linear_forms
from gaitfit.population._theta import accepts as accepts
