"""`gaitfit fit` in new processes: no cache, JAX's persistent XLA cache alone (before), and with the
executable cache (after), in one run.

Each run is a fresh `python -m gaitfit fit --json`; its "timings" give compile (tracing +
lowering + XLA or reading JAX's cache back + loading or storing executables) and solve (the
rest of the fit call); "process" is the wall time of the whole command (imports, data, profile).

- the simulated runner (2 trials of 4 s, default fit settings): no cache; XLA cache cold and
  warm (GAITFIT_EXECUTABLE_CACHE=off); executable cache cold and warm, in its own folder.
- `--rbds`: also the shared runner's three-speed fit (configs/fit.toml, the static trial, 30 s
  trials from ../shared/data/rbds; `--rbds-data data/rbds_sample` for the 10 s sample): XLA cache
  cold and warm, then the executable cache cold and warm in the same folder.

    .venv/bin/python bench/bench_compile_cache.py [--warm-runs 2] [--rbds [--rbds-warm-runs 1] [--rbds-data DIR]]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RBDS_SPEEDS = ("252", "352", "452")


def simulate(folder: Path) -> list[str]:
    from gaitfit.sim.cohort import draw_runner, simulate_trials
    from gaitfit.intake.cohort_files import save_cohort_runner
    cr = draw_runner(0, 7)
    cr = type(cr)(cr.name, cr.sex, cr.height_m, cr.runner, (3.0, 4.0), cr.seed)
    row = save_cohort_runner(folder, cr, simulate_trials(cr))
    return [str(folder / s.split(",")[0]) + "," + ",".join(
        p if not p.startswith("events=") else f"events={folder / p[7:]}" for p in s.split(",")[1:]) for s in row["trials"]]


def rbds_args(data: Path) -> list[str]:
    specs = []
    for s in RBDS_SPEEDS:
        spec = str(data / f"RBDS0041runT{s}.txt")
        if (data / f"RBDS0041runT{s}forces.txt").exists():
            spec += f",forces={data / f'RBDS0041runT{s}forces.txt'}"
        specs += ["--trial", spec]
    return specs + ["--static", str(data / "RBDS0041static.txt"), "--config", str(ROOT / "configs" / "fit.toml")]


def fit_once(args: list[str], out: Path, cache, executables: bool = True) -> dict:
    env = dict(os.environ, GAITFIT_COMPILE_CACHE=str(cache) if cache else "off",
               GAITFIT_EXECUTABLE_CACHE="on" if executables else "off")
    cmd = [sys.executable, "-m", "gaitfit", "fit", *args, "--out", str(out / "p.json"), "--json"]
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if res.returncode not in (0, 1):
        raise SystemExit(res.stderr)
    fit = json.loads(res.stdout)
    return {**fit["timings"], "wall_s": wall, "load": (load0, os.getloadavg()[0]), "laws": fit["laws"]}


def show(label, t):
    print(f"{label:<34} compile {t['compile_s']:6.2f} s (trace {t['trace_s']:.2f}, lower {t['lower_s']:.2f}, "
          f"XLA/cache {t['xla_s']:.2f}, executables load {t['executable_load_s']:.2f} / store "
          f"{t['executable_store_s']:.2f}; {t['compile_cache_hits']} XLA cache hits, {t['executable_cache_hits']} "
          f"executables)  solve {t['solve_s']:6.2f} s  fit {t['total_s']:6.2f} s  process {t['wall_s']:6.2f} s  "
          f"(load average {t['load'][0]:.1f} -> {t['load'][1]:.1f})", flush=True)
    return t


def compare(label, before, after):
    same = before["laws"] == after["laws"]
    print(f"{label}: warm compile {before['compile_s']:.2f} s (XLA cache) -> {after['compile_s']:.2f} s (executables), "
          f"{before['compile_s'] / max(after['compile_s'], 1e-9):.1f}x; process {before['wall_s']:.2f} -> "
          f"{after['wall_s']:.2f} s; laws identical: {same}", flush=True)


def simulated(tmp: Path, warm_runs: int):
    args = sum((["--trial", t] for t in simulate(tmp / "sim")), [])
    show("sim: no cache", fit_once(args, tmp, None))
    show("sim: XLA cache, cold", fit_once(args, tmp, tmp / "xla", executables=False))
    before = [show(f"sim: XLA cache, warm (run {k + 2})", fit_once(args, tmp, tmp / "xla", executables=False))
              for k in range(warm_runs)]
    show("sim: executables, cold", fit_once(args, tmp, tmp / "exe"))
    after = [show(f"sim: executables, warm (run {k + 2})", fit_once(args, tmp, tmp / "exe")) for k in range(warm_runs)]
    compare("sim (last warm runs)", before[-1], after[-1])


def rbds(tmp: Path, data: Path, warm_runs: int):
    args = rbds_args(data)
    show("rbds 3 speeds: XLA cache, cold", fit_once(args, tmp, tmp / "rbds", executables=False))
    before = [show(f"rbds 3 speeds: XLA cache, warm {k + 2}", fit_once(args, tmp, tmp / "rbds", executables=False))
              for k in range(warm_runs)]
    show("rbds 3 speeds: executables, cold", fit_once(args, tmp, tmp / "rbds"))
    after = [show(f"rbds 3 speeds: executables, warm {k + 2}", fit_once(args, tmp, tmp / "rbds"))
             for k in range(warm_runs)]
    compare("rbds 3 speeds (last warm runs)", before[-1], after[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--warm-runs", type=int, default=2)
    ap.add_argument("--rbds", action="store_true", help="also the shared runner's three-speed fit")
    ap.add_argument("--rbds-data", default=str(ROOT.parent / "shared" / "data" / "rbds"))
    ap.add_argument("--rbds-warm-runs", type=int, default=1)
    ap.add_argument("--skip-simulated", action="store_true")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if not a.skip_simulated:
            simulated(tmp, a.warm_runs)
        if a.rbds:
            rbds(tmp, Path(a.rbds_data), a.rbds_warm_runs)


if __name__ == "__main__":
    main()
