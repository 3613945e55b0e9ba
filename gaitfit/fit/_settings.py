"""FitSettings: every default of the fit, defined once (the CLI and configs/fit.toml override)."""
from __future__ import annotations

import math
import numbers
from dataclasses import MISSING, asdict, dataclass, field, fields, replace

from gaitfit.errors import InputError

DEFAULT_LAW_FORM = "power"   # eq 1 as the paper writes it (gaitfit.model.laws.LAW_FORMS lists the others)
DEFAULT_TIMING_FORM = "linear_in_cycle"   # eq 3-4 as the paper writes them (linear in the cycle time)
SIDES = ("symmetric", "asymmetric", "auto")   # FitSettings.sides (gaitfit.fit._sides)


@dataclass(frozen=True)
class FitSettings:
    """Settings of one fit. Times in s, lengths in m, angles in degrees at this edge."""

    normalization: str = "leg"
    law_form: str = DEFAULT_LAW_FORM     # eq 1's form, by name (gaitfit.model.laws.LAW_FORMS)
    timing_form: str = DEFAULT_TIMING_FORM  # eq 3-4's form by name: "NAME" (support and flight) or
                                         # "SUPPORT+FLIGHT" (e.g. inverse_speed+step_closure)
    n_harmonics: int = 4                 # Fourier harmonics of the joint and pelvis profiles
    fit_rate_hz: float = 50.0            # marker frames are subsampled to this rate
    marker_sd_m: float = 0.01            # starting SD of a marker coordinate (re-estimated per point)
    event_sd_s: float = 0.004            # stated SD of a measured event time (re-estimated)
    robust_loss: str = "cauchy"          # "cauchy", "huber" or "none" (IRLS through sqrt weights)
    robust_scale: float = 3.0            # in SDs: where the robust loss starts to bend
    outer_iterations: int = 3            # IRLS / variance-component passes (1 = plain least squares)
    max_steps: int = 100                 # Levenberg-Marquardt steps per pass
    conditioning: str = "fisher"         # "fisher": LM in coordinates whitened by each pass's start information
                                         # (gaitfit.fit._solve); "none": LM in the raw parameters (rtol/atol)
    step_tol_se: float = 0.01            # "fisher": a pass ends when a step moves no parameter combination by
                                         # more than this many standard errors (nor any residual by this many SDs)
    rtol: float = 1e-6                   # "none": Cauchy termination of LM on parameters and cost
    atol: float = 1e-6
    # prior SDs of law coefficients by name (a, b, c1, ...) replacing their forms' own (weak, toward
    # the paper's coefficients: a 1.0, b 0.3, c1 0.3, c0 0.1 time units, d1 0.3, d0 0.1)
    law_prior_sd: dict = field(default_factory=dict)
    table1_prior_sd_deg: float = 10.0    # soft hinge beyond Table 1's running range
    table1_prior_phases: int = 24
    drift_per_s: float = 0.0             # sine terms per second of trial for slow phase drift (0 = off)
    drift_prior_sd: float = 0.05         # cycles
    position_drift_prior_sd_m: float = 0.05  # the same number of terms for the runner's fore-aft wander
    clock_offset: bool = False           # fit a video-vs-pulse clock offset per trial (needs speed changes)
    clock_prior_sd_s: float = 0.1
    speed_dependent_profile: bool = False  # joint profiles linear in speed (several speeds only)
    slope_prior_sd_deg: float = 10.0     # per m/s, for the speed-dependent profile
    speed_slope_gearing: str = "stride_length"  # what the speed-dependent profile follows: eq 1's stride
                                         # length ("stride_length") or the belt speed ("speed");
                                         # gaitfit.model.motion.SpeedSlope
    pulse_speed_window_s: float = 0.2    # centred window of the belt speed from pulses
    trial_cadence_sd: float = 0.0        # >0: each trial's cadence may leave eq 1-2 by this relative SD
    stance_sd_mps: float = 0.0           # >0: a stance foot's contact point moves with the belt, SD of its
                                         # world velocity (m/s) between strike and toe-off (0 = no stance term)
    sides: str = "symmetric"             # "symmetric": both legs one series and one set of lengths; "asymmetric":
                                         # each leg its own (right = shared + Δ/2, left = shared - Δ/2); "auto":
                                         # both fitted, the asymmetric kept where AIC prefers it (gaitfit.fit._sides)
    side_delta_prior_sd_deg: float = 20.0  # weak prior of each Δ coefficient toward 0 (asymmetric model)
    side_length_prior_sd_m: float = 0.03   # weak prior of each leg's thigh/shank/foot difference toward 0

    def __post_init__(self):
        from gaitfit.model.laws import NORMALIZATIONS
        from gaitfit.model.motion import SLOPE_GEARINGS
        _check_types(self)
        if self.normalization not in NORMALIZATIONS:
            raise InputError(f"fit settings: normalization = {self.normalization!r}; expected one of {NORMALIZATIONS}")
        if self.law_form not in stride_forms():
            raise InputError(f"fit settings: law_form = {self.law_form!r}; expected one of {sorted(stride_forms())}")
        timing_form_classes(self.timing_form)
        if self.robust_loss not in ("cauchy", "huber", "none"):
            raise InputError(f"fit settings: robust_loss = {self.robust_loss!r}; expected cauchy, huber or none")
        if self.speed_slope_gearing not in SLOPE_GEARINGS:
            raise InputError(f"fit settings: speed_slope_gearing = {self.speed_slope_gearing!r}; "
                             f"expected one of {SLOPE_GEARINGS}")
        if self.sides not in SIDES:
            raise InputError(f"fit settings: sides = {self.sides!r}; expected one of {SIDES}")
        if self.conditioning not in ("fisher", "none"):
            raise InputError(f"fit settings: conditioning = {self.conditioning!r}; expected fisher or none")
        _check_ranges(self)
        _check_law_prior_sd(self.law_prior_sd)

    def to_dict(self) -> dict:
        return asdict(self)

    def law_forms(self) -> dict:
        """role -> law form class: eq 1 by law_form, eq 3-4 by timing_form."""
        support, flight = timing_form_classes(self.timing_form)
        return {"stride": stride_forms()[self.law_form], "support": support, "flight": flight}


# every numeric setting's allowed range: (low, high, whether low itself is allowed); the bounds
# are what the quantity can be (an SD, a rate, a count), not tuned values
AT_LEAST_1 = (1, None, True)
POSITIVE = (0, None, False)
NOT_NEGATIVE = (0, None, True)
RANGES = {"n_harmonics": AT_LEAST_1, "outer_iterations": AT_LEAST_1, "max_steps": AT_LEAST_1,
          "table1_prior_phases": AT_LEAST_1, "fit_rate_hz": POSITIVE, "marker_sd_m": POSITIVE,
          "event_sd_s": POSITIVE, "robust_scale": POSITIVE, "step_tol_se": POSITIVE, "rtol": POSITIVE,
          "atol": POSITIVE, "table1_prior_sd_deg": POSITIVE, "drift_prior_sd": POSITIVE,
          "position_drift_prior_sd_m": POSITIVE, "clock_prior_sd_s": POSITIVE, "slope_prior_sd_deg": POSITIVE,
          "pulse_speed_window_s": POSITIVE, "drift_per_s": NOT_NEGATIVE, "trial_cadence_sd": (0, 1, True),
          "stance_sd_mps": NOT_NEGATIVE, "side_delta_prior_sd_deg": POSITIVE, "side_length_prior_sd_m": POSITIVE}
OFF_WHEN_ZERO = {"drift_per_s": "0 = no drift terms", "trial_cadence_sd": "0 = cadence from eq 1-2",
                 "stance_sd_mps": "0 = no stance term"}


def _is(value, want: type) -> bool:
    """Whether a setting's value is of its field's kind: a number for a float field (an int too,
    NumPy's too), an integer for an int field; a bool is neither (True is not a rate)."""
    if want in (float, int):
        return isinstance(value, numbers.Real if want is float else numbers.Integral) and not isinstance(value, bool)
    return isinstance(value, want)


def _check_types(s: FitSettings):
    """Each setting of its field's kind, so a config's `fit_rate_hz = "25"` is an error naming the key."""
    for f in fields(s):
        value, want = getattr(s, f.name), type(f.default) if f.default is not MISSING else dict
        if not _is(value, want):
            raise InputError(f"fit settings: {f.name} = {value!r:.60}; expected {want.__name__}")


def _range_text(lo, hi, closed) -> str:
    return f"{'[' if closed else '('}{lo:g}, {'inf)' if hi is None else f'{hi:g}]'}"


def _check_ranges(s: FitSettings):
    for name, (lo, hi, closed) in RANGES.items():
        v = getattr(s, name)
        if not (math.isfinite(v) and (v >= lo if closed else v > lo) and (hi is None or v <= hi)):
            note = f" ({OFF_WHEN_ZERO[name]})" if name in OFF_WHEN_ZERO else ""
            raise InputError(f"fit settings: {name} = {v!r}; expected a number in {_range_text(lo, hi, closed)}{note}")


def known_coefficients() -> list[str]:
    """Every coefficient name a law_prior_sd key may have (a, b, c1, ..., support_k, ...)."""
    from gaitfit.model.laws import coefficient_name
    roles = {"stride": stride_forms(), "support": timing_forms(), "flight": timing_forms()}
    return sorted({coefficient_name(r, k) for r, forms in roles.items() for c in forms.values() for k in c.field_names()})


def _check_law_prior_sd(d: dict):
    known = known_coefficients()
    for k, v in d.items():
        if k not in known:
            raise InputError(f"fit settings: law_prior_sd.{k}: not a law coefficient; expected one of {known}")
        if not _is(v, float) or not (math.isfinite(v) and v > 0):
            raise InputError(f"fit settings: law_prior_sd.{k} = {v!r:.60}; expected a number in (0, inf)")


def _forms_of(*roles: str) -> dict:
    """Registered forms that may stand in any of these roles (their `roles`), in registration order."""
    import gaitfit.model.laws as laws
    return {k: c for k, c in laws.LAW_FORMS.items() if any(laws.accepts(r, c) for r in roles)}


def stride_forms() -> dict:
    """Every registered eq-1 form by name."""
    return _forms_of("stride")


def timing_forms() -> dict:
    """Every registered eq 3-4 form by name."""
    return _forms_of("support", "flight")


def timing_form_classes(name: str) -> tuple:
    """(support class, flight class) of a timing_form value: "NAME" for both roles, or
    "SUPPORT+FLIGHT"; a flight-only form (step_closure) only after the "+"."""
    forms = timing_forms()
    both = [k for k, c in forms.items() if not c.flight_only_form()]
    parts = name.split("+")
    if len(parts) == 1:
        parts = parts * 2
    ok = len(parts) == 2 and parts[0] in both and parts[1] in forms
    if not ok:
        pairs = [f"{a}+{b}" for a in sorted(both) for b in sorted(forms) if forms[b].flight_only_form()]
        raise InputError(f"fit settings: timing_form = {name!r}; expected one of {sorted(both)} (both roles) "
                         f"or SUPPORT+FLIGHT such as {pairs}")
    return forms[parts[0]], forms[parts[1]]


def settings_from_dict(d: dict, *, where: str = "fit settings") -> FitSettings:
    """FitSettings from a parsed TOML/JSON table; unknown keys are an error."""
    known = {f.name for f in fields(FitSettings)}
    unknown = set(d) - known
    if unknown:
        raise InputError(f"{where}: unknown keys {sorted(unknown)}; known: {sorted(known)}")
    try:
        return replace(FitSettings(), **d)
    except InputError as exc:      # the checks speak of "fit settings": say where the values came from
        raise InputError(str(exc).replace("fit settings", where, 1)) from None
