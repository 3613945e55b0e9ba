"""Evaluation as library code: the measurements that the README's and docs' accuracy tables rest on,
importable and smoke-tested (bench/ keeps timings; its eval scripts only print what these return).

`gaitfit.evaluation.events`: marker events against force plates (50 Hz, 20 N reference) and
simulated runners with known events, per runner and per foot, with the pass rule of the events bar.
"""
