"""gaitfit demo: the whole path on the embedded sample data."""
from __future__ import annotations

from pathlib import Path

HELP = "run the demo on the embedded sample: laws of the paper vs a runner, stick figure of a stride"
DEMO_SPEEDS_MPS = (2.5, 3.5, 4.5)
DEMO_SEED = 1


def add_arguments(p):
    from gaitfit.defaults import DEMO_OUT_DIR
    p.add_argument("--out", default=DEMO_OUT_DIR, help=f"output folder (default {DEMO_OUT_DIR}, git-ignored)")


def laws_table(runner, speeds) -> str:
    from gaitfit.laws import GaitLaws, gait_timing
    paper = GaitLaws()
    head = (f"{'speed':>6} | {'':8} {'stride m':>9} {'cycle s':>8} {'support s':>9} {'flight s':>8} "
            f"{'cadence steps/min':>17} {'duty':>5} {'closure s':>9}")
    lines = [head, "-" * len(head)]
    for v in speeds:
        for label, laws in (("paper", paper), ("runner", runner.laws)):
            t = gait_timing(laws, v, runner.body)
            lines.append(f"{v:6.2f} | {label:8} {float(t.stride_length_m):9.3f} {float(t.cycle_time_s):8.3f} "
                         f"{float(t.support_time_s):9.3f} {float(t.flight_time_s):8.3f} {float(t.cadence_spm):17.1f} "
                         f"{float(t.duty_factor):5.2f} {float(t.closure_error_s):9.3f}")
    return "\n".join(lines)


def stride_figure(runner, speed_mps, path: Path):
    import jax
    import jax.numpy as jnp
    import numpy as np

    from gaitfit.laws import gait_timing
    from gaitfit.motion import pose_points_2d
    from gaitfit.plots.stick import save_stride_figure
    from gaitfit.skeleton import MODEL_POINTS

    phases = jnp.linspace(0.0, 1.0, 9)[:-1]
    frames = np.asarray(jax.vmap(lambda p: pose_points_2d(runner.skeleton, runner.profile, p))(phases))
    t = gait_timing(runner.laws, speed_mps, runner.body)
    title = (f"simulated runner at {speed_mps} m/s, one stride (phase 0 = right foot strike, step 1/8): "
             f"stride {float(t.stride_length_m):.2f} m, cadence {float(t.cadence_spm):.0f} steps/min")
    return save_stride_figure(path, frames, MODEL_POINTS, title=title, spacing_m=0.9)


def run(args) -> int:
    from gaitfit.laws import DEFAULT_NORMALIZATION
    from gaitfit.simulate import sample_runner

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runner = sample_runner(DEMO_SEED)
    print(f"gaitfit demo -> {out}")
    print(f"\n1. The paper's gait laws (eq 1-4, normalisation {DEFAULT_NORMALIZATION!r}) next to a simulated "
          f"runner (seed {DEMO_SEED}, height {float(runner.skeleton.height_m):.2f} m, "
          f"leg {float(runner.skeleton.leg_length_m):.2f} m):\n")
    print(laws_table(runner, DEMO_SPEEDS_MPS))
    fig = stride_figure(runner, DEMO_SPEEDS_MPS[1], out / "stride.png")
    print(f"\n   stick figure of one stride: {fig}")
    return 0
