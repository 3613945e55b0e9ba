"""Law-only fits of many simulated runners (eq 1-4 from given events): one vmapped Gauss-Newton call.

Baseline in the same process: scipy.optimize.least_squares per runner on the same jitted
residuals and Jacobian (a loop over a sample of runners, scaled to the whole cohort).

    .venv/bin/python bench/bench_lawfit.py [--runners 1000] [--baseline-sample 100] [--timing-form NAME]

--timing-form fits eq 3-4 in another form (e.g. inverse_speed+step_closure; the simulated
runners' truth is the paper's forms, so only eq 1's recovery is printed against it).
"""
from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np


def simulate(n: int, seed: int):
    """The cohort's LawData and true theta (kept in out/ so that a rerun skips the simulation)."""
    from pathlib import Path
    from gaitfit.population import LawData
    cache = Path("out") / f"bench_lawfit_{n}_{seed}.npz"
    if cache.is_file():
        z = np.load(cache)
        return LawData(**{k: jnp.asarray(z[k]) for k in LawData.__dataclass_fields__}), z["truth"]
    data, truth = _simulate(n, seed)
    cache.parent.mkdir(exist_ok=True)
    np.savez(cache, truth=truth, **{k: np.asarray(getattr(data, k)) for k in LawData.__dataclass_fields__})
    return data, truth


def _simulate(n: int, seed: int):
    from gaitfit.sim.cohort import draw_cohort, simulate_trial_events
    from gaitfit.population import laws_to_theta, stack_law_data, trial_durations
    crs = draw_cohort(n, seed)
    durs = [[trial_durations(e, v) for v, e in simulate_trial_events(c)] for c in crs]
    data = stack_law_data(durs, [float(c.runner.skeleton.leg_length_m) for c in crs],
                          [float(c.runner.skeleton.height_m) for c in crs])
    return data, np.stack([laws_to_theta(c.runner.laws) for c in crs])


def time_vmapped(data, forms=None, n_repeat=5):
    from gaitfit.population import fit_laws_batch, prior_theta
    pm = jnp.asarray(prior_theta(forms)[0])
    th0, zeros = jnp.tile(pm, (data.leg_length_m.shape[0], 1)), jnp.zeros(pm.size)
    t0 = time.perf_counter()
    jax.block_until_ready(fit_laws_batch(th0, data, pm, zeros, "leg", forms))
    first = time.perf_counter() - t0
    runs = []
    for _ in range(n_repeat):
        t0 = time.perf_counter()
        th, _, _ = jax.block_until_ready(fit_laws_batch(th0, data, pm, zeros, "leg", forms))
        runs.append(time.perf_counter() - t0)
    return np.asarray(th), first, runs


def time_scipy(data, n: int, forms=None):
    from scipy.optimize import least_squares
    from gaitfit.population import prior_theta
    from gaitfit.population.internal import law_residuals
    start = prior_theta(forms)[0]
    z = jnp.zeros(start.size)
    f = jax.jit(lambda th, d: law_residuals(th, d, z, z, "leg", forms))
    J = jax.jit(jax.jacfwd(lambda th, d: law_residuals(th, d, z, z, "leg", forms)))
    one = lambda i: jax.tree_util.tree_map(lambda a: a[i], data)
    d0 = one(0)
    f(jnp.asarray(start), d0), J(jnp.asarray(start), d0)      # compile outside the timing
    out, t0 = [], time.perf_counter()
    for i in range(n):
        d = one(i)
        r = least_squares(lambda th: np.asarray(f(jnp.asarray(th), d)), start,
                          jac=lambda th: np.asarray(J(jnp.asarray(th), d)), method="lm")
        out.append(r.x)
    return np.asarray(out), time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runners", type=int, default=1000)
    ap.add_argument("--baseline-sample", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timing-form", help="eq 3-4's form(s), NAME or SUPPORT+FLIGHT (default: the paper's)")
    a = ap.parse_args()
    forms = None
    if a.timing_form:
        from gaitfit.fit import timing_form_classes
        forms = dict(zip(("support", "flight"), timing_form_classes(a.timing_form)))
    t0 = time.perf_counter()
    data, truth = simulate(a.runners, a.seed)
    print(f"simulated {a.runners} runners' events in {time.perf_counter() - t0:.1f} s "
          f"({int(np.sum(data.cycle_w))} strides, pad {data.cycle_w.shape[1]})")
    th, first, runs = time_vmapped(data, forms)
    med = float(np.median(runs))
    print(f"gaitfit vmapped law-only fit ({a.timing_form or 'the paper forms'}), {a.runners} runners: median {med:.3f} s (min {min(runs):.3f}, "
          f"max {max(runs):.3f}); first call incl. compile {first:.2f} s")
    err = np.abs(th[:, :2] - truth[:, :2])          # eq 1 (log a, b): the same coordinates in every timing form
    print(f"  recovery |theta - truth| median: log a {np.median(err[:, 0]):.4f}, b {np.median(err[:, 1]):.4f}")
    ref, base_s = time_scipy(data, a.baseline_sample, forms)
    scaled = base_s * a.runners / a.baseline_sample
    agree = float(np.max(np.abs(ref - th[: a.baseline_sample])))
    print(f"scipy least_squares (lm, jitted residuals + Jacobian) loop: {base_s:.2f} s for {a.baseline_sample} runners "
          f"-> {scaled:.1f} s for {a.runners}; ratio {scaled / med:.0f}x; max |theta difference| {agree:.1e}")


if __name__ == "__main__":
    main()
