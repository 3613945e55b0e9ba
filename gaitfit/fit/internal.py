"""What tests and evaluation code need of gaitfit.fit beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private modules."""
from gaitfit.fit._compare import convert_laws as convert_laws
from gaitfit.fit._compare import information_criteria as gaussian_information_criteria
from gaitfit.fit._data import contacts as contacts
from gaitfit.fit._data import stance_intervals as stance_intervals
from gaitfit.fit._data import stance_points as stance_points
from gaitfit.fit._lack_of_fit import TimingLackOfFit as TimingLackOfFit
from gaitfit.fit._lack_of_fit import power_law_lack_of_fit as power_law_lack_of_fit
from gaitfit.fit._lack_of_fit import stride_form_by_lack_of_fit as stride_form_by_lack_of_fit
from gaitfit.fit._lack_of_fit import timing_form_by_lack_of_fit as timing_form_by_lack_of_fit
from gaitfit.fit._lack_of_fit import timing_lack_of_fit as timing_lack_of_fit
from gaitfit.fit._params import FitParams as FitParams
from gaitfit.fit._params import law_vector as law_vector
from gaitfit.fit._params import lengths_from_skeleton as lengths_from_skeleton
from gaitfit.fit._problem import build_problem as build_problem
from gaitfit.fit._residuals import data_residuals as data_residuals
from gaitfit.fit._residuals import residuals as residuals
from gaitfit.fit._result import _measured as measured
from gaitfit.fit._solve import Pass as Pass
from gaitfit.fit._solve import solve_lm as solve_lm
from gaitfit.fit._solve import whitening as whitening
from gaitfit.fit._status import WANDER_PERMUTATIONS as WANDER_PERMUTATIONS
from gaitfit.fit._status import cycle_residual as cycle_residual
from gaitfit.fit._status import lack_of_fit as lack_of_fit
from gaitfit.fit._status import pose_misfit as pose_misfit
from gaitfit.fit._status import status_of as status_of
from gaitfit.fit._status import strike_wander as strike_wander
from gaitfit.fit._terms import STANCE_POINTS as STANCE_POINTS
from gaitfit.fit._terms import StanceTerm as StanceTerm
from gaitfit.fit._terms import TRIAL_TERMS as TRIAL_TERMS
from gaitfit.fit._terms import bread_factor as bread_factor
from gaitfit.fit._terms import robust_weight as robust_weight
from gaitfit.fit._terms import start_terms as start_terms
from gaitfit.fit._uncertainty import covariance as covariance

__all__ = [
    "convert_laws",
    "gaussian_information_criteria",
    "contacts",
    "stance_intervals",
    "stance_points",
    "TimingLackOfFit",
    "power_law_lack_of_fit",
    "stride_form_by_lack_of_fit",
    "timing_form_by_lack_of_fit",
    "timing_lack_of_fit",
    "FitParams",
    "law_vector",
    "lengths_from_skeleton",
    "build_problem",
    "data_residuals",
    "residuals",
    "measured",
    "Pass",
    "solve_lm",
    "whitening",
    "WANDER_PERMUTATIONS",
    "cycle_residual",
    "lack_of_fit",
    "pose_misfit",
    "status_of",
    "strike_wander",
    "STANCE_POINTS",
    "StanceTerm",
    "TRIAL_TERMS",
    "bread_factor",
    "robust_weight",
    "start_terms",
    "covariance",
]
