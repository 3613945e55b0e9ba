"""The report's figures read as a sports scientist needs: every axis labelled, legends that name
left and right, the trials, the Table 1 band, frozen joints and undetermined laws; checked on
matplotlib's objects, not pixels."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from gaitfit.io.profile_file import load_profile  # noqa: E402
from gaitfit.plots import report  # noqa: E402


@pytest.fixture(scope="module")
def profile(fitted_profile):
    return load_profile(fitted_profile)


def _legend_texts(ax) -> list[str]:
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def test_every_axis_is_labelled(profile):
    figs = list(report.report_figures(plt, profile, profile.fit["report"]))
    assert len(figs) == len(report.FIGURES)
    for name, fig in zip(report.FIGURES, figs):
        for ax in fig.axes:
            assert ax.get_ylabel(), (name, ax.get_title())
            assert ax.get_xlabel() or name == "marker_rmse.png", (name, ax.get_title())
        plt.close(fig)


def test_markers_legend_is_outside_the_points(profile):
    fig = report.markers_figure(plt, profile.fit["report"])
    ax = fig.axes[0]
    texts = _legend_texts(ax)
    assert "R.hip" in texts and "L.hip" in texts
    fig.canvas.draw()
    leg_box = ax.get_legend().get_window_extent()
    assert leg_box.x0 >= ax.get_window_extent().x1 - 1       # beside the axes, hiding no point
    plt.close(fig)


def test_joint_angles_legend_names_trials_band_and_frozen(profile):
    fig = report.angles_figure(plt, profile, profile.fit["report"])
    trial = profile.fit["report"]["trials"][0]["name"]
    frozen = report._frozen_joints(profile)
    by_title = {ax.get_title(): _legend_texts(ax) for ax in fig.axes}
    for joint, texts in by_title.items():
        if joint != "trunk_lean":
            assert "Table 1 running range" in texts, (joint, texts)
        if joint in frozen:
            assert "fitted" not in texts and any(t.startswith("frozen") for t in texts)
        else:
            assert "fitted" in texts
        if profile.fit["report"]["trials"][0]["observed_angle_deg"].get(joint) is not None:
            assert trial in texts, (joint, texts)
    plt.close(fig)


def test_laws_figure_shows_intervals_and_says_what_is_not_determined(profile):
    fig = report.laws_figure(plt, profile)
    nd = profile.fit["identifiability"]["not_determined"]
    assert nd, "one simulated speed: a and b cannot be determined"
    texts = _legend_texts(fig.axes[0])
    assert any("not determined" in t for t in texts)
    assert any("95% interval" in t for t in texts)
    assert [ax.get_ylabel() for ax in fig.axes] == list(report.LAW_AXES.values())
    plt.close(fig)


def test_stride_figure_names_left_and_right(tmp_path):
    from gaitfit.plots.stick import save_stride_figure
    from gaitfit.model.skeleton import MODEL_POINTS
    captured = {}
    orig = plt.close

    def keep(fig=None):
        captured["fig"] = fig
        return orig(fig)
    plt.close = keep
    try:
        save_stride_figure(tmp_path / "s.png", np.zeros((2, len(MODEL_POINTS), 2)), MODEL_POINTS, title="t",
                           spacing_m=1.0)
    finally:
        plt.close = orig
    texts = _legend_texts(captured["fig"].axes[0])
    assert {"right side", "left side"} <= set(texts)
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_sides_figure_shows_each_leg_at_each_trials_speed(profile):
    """One right and one left curve per trial in every panel, the legend naming the trial's speed;
    the curves are the replayed profile at that speed (the runtime's pose, by hand here)."""
    from gaitfit.model.skeleton import ANG
    from gaitfit.runtime.model import RuntimeModel
    fig = report.sides_figure(plt, profile)
    trials = profile.fit["trials"]
    knee = [ax for ax in fig.axes if ax.get_title() == "knee"][0]
    fitted = [ln for ln in knee.get_lines() if ln.get_linestyle() in ("-", "--")]
    assert len(fitted) == 2 * len(trials)
    texts = _legend_texts(fig.axes[0])
    assert any("right" in t for t in texts) and any("left" in t for t in texts) and "measured left" in texts
    assert all(any(f"{t['measured']['speed_mps']:.2f} m/s" in x for x in texts) for t in trials)
    m = RuntimeModel.from_profile(profile)
    v = trials[0]["measured"]["speed_mps"]
    left = fitted[1].get_ydata()
    assert left[30] == pytest.approx(np.rad2deg(m.angles_rad(0.3 + 0.5, v)[ANG["l_knee"]]), abs=1e-9)
    # each leg's measured means: the left's own knee angles, on its own phase
    crosses = [ln for ln in knee.get_lines() if ln.get_marker() == "x"]
    want = np.asarray([np.nan if y is None else y for y in
                       profile.fit["report"]["trials"][0]["observed_angle_deg_by_side"]["left"]["knee"]], float)
    np.testing.assert_allclose(crosses[0].get_ydata(), want)
    fit_left = np.rad2deg([m.angles_rad(p + 0.5, v)[ANG["l_knee"]] for p in (np.arange(want.size) + 0.5) / want.size])
    assert np.nanmax(np.abs(want - fit_left)) < 10.0      # the measured left knee is near the fitted left knee
    plt.close(fig)
    text = report.summary_text(profile)
    assert "knee at strike" in text and "foot strike:" in text and "mean cycle" in text


def test_a_point_never_seen_is_left_out_of_the_rmse_figure_and_summary():
    """The demo's video profile has landmarks the camera never saw (RMSE None): report tracebacked on them."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gaitfit.plots.report import rmse_figure, seen_rmse
    rmse = seen_rmse({"marker_rmse_m": {"R.knee": 0.01, "R.hip": None, "L.toe": 0.03}})
    assert rmse == {"R.knee": 0.01, "L.toe": 0.03}
    fig = rmse_figure(plt, rmse)
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["L.toe", "R.knee"]
    plt.close(fig)
