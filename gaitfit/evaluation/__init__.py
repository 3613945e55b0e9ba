"""Evaluation as library code: the measurements that the README's and docs' accuracy tables rest on,
importable and smoke-tested on small data (tests/evaluation/); bench/ keeps timings, and its eval
scripts only print what these return. One module per evaluation (the bench script that prints it):

`events`: marker events against force plates (50 Hz, 20 N reference) and simulated runners with known
events, per runner and per foot, with the pass rule of the events bar. `sole_events`: the sole method's
rows (bench/eval_sole_events.py). `events_loto` with `toe_pivot` and `coordinate_events`: the
leave-one-trial-out events table (bench/eval_events.py). `planted_events` (bench/eval_planted_events.py),
`toe_release` (bench/eval_toe_release.py). `recovery`: parameter recovery and interval calibration on
simulated runners (bench/eval_recovery.py). `rbds`: the shared runner's joint fit and speed hold-outs
(bench/eval_rbds.py). `law_forms` (bench/compare_law_forms.py), `law_shape` (bench/law_shape_check.py),
`saturating_coordinate` (bench/saturating_coordinate.py). `sliding`: foot sliding of replayed profiles
(bench/bench_sliding.py, bench/eval_sliding_sim.py). `sides`: per-side features against the lab's
(bench/eval_sides_rbds.py). `tracking`, `calibration`, `video_fit`: the video path
(bench/eval_tracking.py, eval_calibration.py, eval_video_fit.py). `defaults`: population defaults on a
simulated cohort (bench/eval_defaults.py). `planted_default`: the planted default profile's solver and
check (bench/solve_planted_default.py).

The modules import their heavy dependencies (cv2 through gaitfit.vision) inside functions or only
when imported themselves: `import gaitfit.evaluation` imports none of them.
"""
