"""FitStatus: how a fit ended, with what to do about it (the result never hides a failure).

A converged solve is not yet a good fit. The strikes place the phase (a right strike at
phase n, a left at n + 1/2), and a measured event time has independent errors from stride
to stride (each strike is found from its own contact). So when the model follows the
runner, a trial's strike residuals in time order are exchangeable noise. When the runner's
cadence wanders over the trial (real runners' does: each stride time varies, so the strike
times are a random walk about any constant cadence) or the laws miss a trial's cadence, the
fitted phase drifts away from the strikes and the residuals form a slow, serially correlated
curve: on the shared runner's 10 s sample fitted without drift terms, 10-62 ms RMS, with
marker RMSE 64-163 mm instead of 18-21 mm.

`strike_wander` measures that per trial: after each foot's mean (a left/right asymmetry is
a constant, not a wander), the mean square successive difference (von Neumann) d2 gives the
strike-to-strike scatter sqrt(d2 / 2), and what the total variance s2 holds beyond it is the
slow part, sqrt(s2 - d2 / 2). The serial correlation is tested by permuting the residuals'
order (distribution free: no normality of heavy-tailed event errors assumed; fitting the
phase removes slow components, so the test is conservative). A trial lacks fit when both:
- the correlation is significant at WANDER_ALPHA for the whole fit (Bonferroni over its
  trials): it is not chance;
- its slow part exceeds the stated SD of an event time (FitSettings.event_sd_s): the
  model's phase misses the strikes by more than they are measured to.

A second lack of fit shows in the markers of fits over several trials. The pose that
repeats every stride (each trial's marker residuals averaged in POSE_BINS bins of the
measured strides' phase: right strike to right strike, the model's own phase not used) is
what one profile for all trials must share; where it differs between the trials, the
runner's kinematics change with speed and the profile does not follow. Its part that differs
between trials (each trial's cycle minus the trials' mean, RMS per coordinate: the pose
misfit) is a lack of fit when both:
- it exceeds the stated SD of a marker coordinate (FitSettings.marker_sd_m): the fitted pose
  at one speed is off by more than the fit assumes the markers scatter;
- it is most of the trial's misfit (more than POSE_SHARE of the marker residuals' variance
  per coordinate): the main error is the one profile, not stride-to-stride variation, noise
  or the planar chain's limits, which every trial shares.
(The bin averages cut the stride-to-stride scatter by sqrt(strides per bin), so noise alone
stays far below marker_sd_m.) On the shared runner's 10 s sample with drift terms but one
profile for all speeds: 54 / 9 / 47 mm, 72 / 46 / 122 % of the misfit variance (marker RMSE
89 / 18 / 60 mm); with configs/fit.toml's profile linear in speed 5 / 8 / 6 mm, 15-27 %; the
demo's video-only fit of the same sample, 6 / 9 / 7 mm, 9-19 %.

Then the status is LACK_OF_FIT (exit 1) and the message says which setting follows the
runner (drift_per_s, trial_cadence_sd, speed_dependent_profile: configs/fit.toml's lab settings).
"""
from __future__ import annotations

import enum

import numpy as np
import optimistix as optx


class FitStatus(enum.StrEnum):
    """The outcome of a fit. A str enum: it prints and serialises as its value."""

    OK = "ok"
    MAX_STEPS = "max_steps"
    FAILED = "failed"
    LACK_OF_FIT = "lack_of_fit"


MAX_STEPS_ADVICE = ("the last pass stopped at max_steps before converging: raise max_steps or check the start "
                    "(events, speeds); intervals are unreliable")
# optimistix's least_squares reports its own step limit as nonlinear_max_steps_reached; the
# plain max_steps_reached is the inner (linear) solvers' code. Both mean "raise max_steps".
STEP_LIMITS = (optx.RESULTS.nonlinear_max_steps_reached, optx.RESULTS.max_steps_reached)
NON_FINITE_ADVICE = "the solver produced non-finite parameters: check the inputs (units, marker names, events)"
WANDER_ALPHA = 0.001           # false-alarm rate of the strike-wander test over one fit's trials
WANDER_PERMUTATIONS = 19999    # orderings drawn for the permutation test (p resolution 5e-5)
POSE_SHARE = 0.5               # "most of the misfit": the pose misfit's share of the residual variance
POSE_BINS = 20                 # phase bins of the repeating pose (5 per cycle of the 4th harmonic)
WANDER_SEED = 0                # the test is reproducible: the same residuals give the same p


def status_of(passes, theta) -> tuple[FitStatus, str]:
    """(status, message) from the solver's result code of the last pass and the parameters."""
    last = passes[-1].result
    if not np.all(np.isfinite(np.asarray(theta))):
        return FitStatus.FAILED, NON_FINITE_ADVICE
    if last == optx.RESULTS.successful:
        steps = sum(p.steps for p in passes)
        return FitStatus.OK, f"converged in {steps} Levenberg-Marquardt steps over {len(passes)} passes"
    if last in STEP_LIMITS:
        return FitStatus.MAX_STEPS, MAX_STEPS_ADVICE
    return FitStatus.FAILED, f"the solver stopped: {optx.RESULTS[last]!s}"


def strike_wander(t_s, foot_offset, residual_s) -> dict:
    """Serial structure of one trial's strike residuals (s; any order, NaN-free): n, the
    strike-to-strike scatter, the slow part (both s) and the permutation p of the correlation."""
    order = np.argsort(t_s)
    r, foot = np.asarray(residual_s, float)[order], np.asarray(foot_offset)[order]
    z = r.copy()
    for f in np.unique(foot):
        z[foot == f] -= z[foot == f].mean()
    n = z.size
    if n < 3 or not np.any(z):
        return {"n": n, "scatter_s": 0.0, "slow_s": 0.0, "p": 1.0}
    d2 = np.mean(np.diff(z) ** 2)
    rng, below = np.random.default_rng(WANDER_SEED), 0
    for m in np.diff(np.r_[0:WANDER_PERMUTATIONS:1000, WANDER_PERMUTATIONS]):     # 1000 orderings at a time
        perm = rng.permuted(np.tile(z, (m, 1)), axis=1)
        below += np.count_nonzero(np.mean(np.diff(perm, axis=1) ** 2, axis=1) <= d2)
    p = (1 + below) / (1 + WANDER_PERMUTATIONS)
    s2 = np.mean(z ** 2)
    return {"n": n, "scatter_s": float(np.sqrt(d2 / 2)), "slow_s": float(np.sqrt(max(s2 - d2 / 2, 0.0))),
            "p": float(p)}


def wandering(stats: dict, n_trials: int, event_sd_s: float) -> bool:
    """Whether one trial's strike_wander shows a lack of fit (see the module docstring)."""
    return stats["p"] < WANDER_ALPHA / max(n_trials, 1) and stats["slow_s"] > event_sd_s


def cycle_residual(t_s, residual_m, valid, right_strikes_s, bins: int = POSE_BINS) -> np.ndarray:
    """[bin, point, 2] mean marker residual per phase bin of the measured strides (phase 0 at each
    right strike, linear between them; frames outside the first and last strike left out; NaN
    where a bin has no sample of a point)."""
    strikes = np.sort(np.asarray(right_strikes_s, float))
    out = np.full((bins,) + np.shape(residual_m)[1:], np.nan)
    if strikes.size < 2:
        return out
    phase = np.interp(t_s, strikes, np.arange(strikes.size), left=np.nan, right=np.nan)
    inside = np.isfinite(phase)
    b = np.floor(np.mod(phase[inside], 1.0) * bins).astype(int)
    r, v = np.asarray(residual_m)[inside], np.asarray(valid)[inside] > 0
    for k in range(bins):
        n = np.sum(v[b == k], axis=0)
        total = np.sum(np.where(v[b == k][..., None], r[b == k], 0.0), axis=0)
        out[k] = np.where((n > 0)[:, None], total / np.maximum(n, 1)[:, None], np.nan)
    return out


def rmse_split(t_s, residual_m, valid, right_strikes_s, bins: int = POSE_BINS) -> dict:
    """The marker RMSE (of each point's 2D distance, as marker_rmse_all_m) over the frames between the
    first and last right strike, split into the misfit of the mean cycle (each frame's residual
    replaced by its point's mean residual in its phase bin, cycle_residual) and the stride-to-stride
    scatter about that mean: total^2 = mean_cycle^2 + stride_to_stride^2 exactly (the bin means are
    the samples' own). Strides as measured (phase 0 at each right strike). NaN with fewer than two
    strikes."""
    strikes = np.sort(np.asarray(right_strikes_s, float))
    nan = {"total_m": float("nan"), "mean_cycle_m": float("nan"), "stride_to_stride_m": float("nan")}
    if strikes.size < 2:
        return nan
    phase = np.interp(t_s, strikes, np.arange(strikes.size), left=np.nan, right=np.nan)
    inside = np.isfinite(phase)
    b = np.floor(np.mod(phase[inside], 1.0) * bins).astype(int)
    r, v = np.asarray(residual_m)[inside], np.asarray(valid)[inside] > 0
    mean = cycle_residual(t_s, residual_m, valid, right_strikes_s, bins)[b]        # [frame, point, 2]
    n = max(int(v.sum()), 1)
    sq = lambda x: float(np.sum(np.where(v, np.sum(np.nan_to_num(x) ** 2, axis=-1), 0.0)) / n)
    m2, s2 = sq(mean), sq(r - mean)
    return {"total_m": float(np.sqrt(m2 + s2)), "mean_cycle_m": float(np.sqrt(m2)), "stride_to_stride_m": float(np.sqrt(s2))}


def pose_misfit(cycles) -> list[float]:
    """Per trial, the RMS (per coordinate) of its cycle_residual minus the trials' mean, over the
    bins and points every compared trial has (m). A trial without a cycle residual (fewer than two
    strikes) is left out of the comparison and gets 0, so it cannot blank the others; 0 with fewer
    than two trials to compare."""
    c = np.stack(cycles)
    compared = np.flatnonzero([np.isfinite(x).any() for x in c])
    out = [0.0] * len(cycles)
    seen = np.all(np.isfinite(c[compared]), axis=0)
    if compared.size < 2 or not seen.any():
        return out
    dev = c[compared][:, seen] - c[compared][:, seen].mean(axis=0)
    for k, x in zip(compared, dev):
        out[k] = float(np.sqrt(np.mean(x ** 2)))
    return out


def _advice(settings, n_trials: int) -> str:
    missing = [k for k, off in (("drift_per_s", settings.drift_per_s == 0),
                                ("trial_cadence_sd", settings.trial_cadence_sd == 0 and n_trials > 1)) if off]
    if missing:
        return (f"fit with slow phase-drift terms and free trial cadences ({' and '.join(missing)} > 0; "
                f"for lab trials --config configs/fit.toml)")
    return f"raise drift_per_s (now {settings.drift_per_s:g} terms per second) or check the strike events"


def _pose_advice(settings) -> str:
    if not settings.speed_dependent_profile:
        return "fit joint profiles that change with speed (speed_dependent_profile = true, as in configs/fit.toml)"
    return "the profile's linear change with speed does not follow it: fit fewer speeds at a time"


def _wander_problem(names, wander, rmse, settings) -> str:
    bad = [k for k, w in enumerate(wander) if wandering(w, len(wander), settings.event_sd_s)]
    if not bad:
        return ""
    each = "; ".join(f"{names[k]}: {1e3 * wander[k]['slow_s']:.1f} ms (strike-to-strike scatter "
                     f"{1e3 * wander[k]['scatter_s']:.1f} ms, p = {wander[k]['p']:.1g}), marker RMSE "
                     f"{1e3 * rmse[k]:.0f} mm" for k in bad)
    return (f"the strike times wander slowly from the fitted phase by more than an event time's stated SD "
            f"(event_sd_s = {1e3 * settings.event_sd_s:g} ms), so the cadence changed over the trial or the laws "
            f"miss it and the fitted poses are out of step: {each}; {_advice(settings, len(names))}")


def pose_share(pose_m: float, marker_rmse_m: float) -> float:
    """The pose misfit's share of a trial's marker residual variance per coordinate (RMSE of the
    point distance / sqrt 2); above 1 where the trials' mean cycle residual has the other sign."""
    return pose_m ** 2 / max(marker_rmse_m ** 2 / 2, 1e-30)


def _pose_problem(names, pose, rmse, settings) -> str:
    bad = [k for k, x in enumerate(pose) if x > settings.marker_sd_m and pose_share(x, rmse[k]) > POSE_SHARE]
    if not bad:
        return ""
    each = "; ".join(f"{names[k]}: {1e3 * pose[k]:.0f} mm against a misfit of {1e3 * rmse[k] / np.sqrt(2):.0f} mm "
                     f"per coordinate (marker RMSE {1e3 * rmse[k]:.0f} mm)" for k in bad)
    return (f"the pose that repeats every stride differs between the trials by more than a marker coordinate's "
            f"stated SD (marker_sd_m = {1e3 * settings.marker_sd_m:g} mm) and makes most of the misfit, so one "
            f"profile does not fit every speed: {each}; {_pose_advice(settings)}")


def events_caveat(names, caveats) -> str:
    """The flag a converged fit carries when its support and flight rest on events the method cannot
    vouch for (gaitfit.events.EventQuality: no plates, a pattern or marker set outside the validation):
    their validated SD widens the event terms, but a systematic error is in none of the intervals."""
    bad = [f"{n}: {c}" for n, c in zip(names, caveats) if c]
    if not bad:
        return ""
    return ("; timing not vouched for: the support and flight times rest on events the method cannot vouch "
            "for, and their intervals hold none of its systematic error (" + "; ".join(bad) +
            "); give force plates (forces=) for timing to trust")


def lack_of_fit(status, message, names, checks: dict, settings) -> tuple[FitStatus, str]:
    """(status, message): LACK_OF_FIT where a converged fit's strikes wander from its phase or its
    trials' repeating poses differ. checks: per trial lists "strike_wander" (strike_wander's
    dicts), "pose_misfit_m" and "marker_rmse_m"; names the trials'."""
    rmse = checks["marker_rmse_m"]
    problems = [p for p in (_wander_problem(names, checks["strike_wander"], rmse, settings),
                            _pose_problem(names, checks["pose_misfit_m"], rmse, settings)) if p]
    if status != FitStatus.OK or not problems:
        return status, message
    return FitStatus.LACK_OF_FIT, f"lack of fit ({message}): " + ". And ".join(problems)
