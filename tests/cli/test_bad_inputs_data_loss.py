"""Inputs are sacred, names are data: the bad-input table's data-loss and path-escape classes (issue 29).

The issue's cases: `replay --pulses X --out X` replaced the treadmill log with poses, `events X --csv X`
the markers, `track V --overlay V` the source video, `live --replay-reports X --out X` the raw
recording; a lack-of-fit fit replaced the good profile at --out; a report into a folder holding another
report left a mix of two; a batch runner named `..` wrote outside OUT/runners. Each case checks the
exit code, that the error names both paths, and that every input is byte-for-byte what it was.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import types
from pathlib import Path

import pytest

from gaitfit.cli import main
from gaitfit.io.profile_file import profile_to_dict
from gaitfit.model.profile import paper_default_profile


def run_cli(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def digest(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and not p.is_symlink()}


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    out = tmp_path_factory.mktemp("loss") / "sim"
    assert main(["simulate", "--speed", "3", "--duration", "2", "--paper-kinematics", "--out", str(out)]) == 0
    return out


@pytest.fixture
def w(simulated, tmp_path):
    """A simulated run's files, a profile, a reports-like file, a fake video; links to some of them."""
    shutil.copytree(simulated, tmp_path / "sim")
    (tmp_path / "good.json").write_text(json.dumps(profile_to_dict(paper_default_profile())))
    (tmp_path / "reports.csv").write_text("# a recording of raw reports\n1,2,3\n")
    (tmp_path / "v.avi").write_bytes(b"RIFF not really a video")
    os.link(tmp_path / "sim" / "pulses.csv", tmp_path / "hard.csv")
    os.symlink(tmp_path / "sim" / "markers2d.csv", tmp_path / "soft.csv")
    return tmp_path


CASES = [
    # (id, argv(w), output option, input text named in the error)
    ("replay-pulses-onto-itself", lambda w: ["replay", "--pulses", w / "sim/pulses.csv", "--out", w / "sim/pulses.csv"],
     "--out", "--pulses"),
    ("replay-pulses-other-spelling", lambda w: ["replay", "--pulses", w / "sim/pulses.csv", "--out",
                                                f"{w}/sim/../sim/./pulses.csv"], "--out", "--pulses"),
    ("replay-pulses-hard-link", lambda w: ["replay", "--pulses", w / "sim/pulses.csv", "--out", w / "hard.csv"],
     "--out", "--pulses"),
    ("events-csv-onto-markers", lambda w: ["events", w / "sim/markers2d.csv", "--belt-speed", "3", "--csv",
                                           w / "sim/markers2d.csv"], "--csv", "trial"),
    ("events-csv-onto-symlink", lambda w: ["events", w / "sim/markers2d.csv", "--belt-speed", "3", "--csv", w / "soft.csv"],
     "--csv", "trial"),
    ("track-overlay-onto-video", lambda w: ["track", w / "v.avi", "--markerset", "video_side", "--out", w / "t.csv",
                                            "--overlay", w / "v.avi"], "--overlay", "video"),
    ("live-out-onto-reports", lambda w: ["live", "--replay-reports", w / "reports.csv", "--out", w / "reports.csv"],
     "--out", "--replay-reports"),
    ("replay-metrics-onto-profile", lambda w: ["replay", w / "good.json", "--pulses", w / "sim/pulses.csv",
                                               "--out", w / "r.csv", "--metrics-json", w / "good.json"],
     "--metrics-json", "profile"),
    ("fit-report-is-the-trial-folder", lambda w: ["fit", "--trial", f"{w / 'sim'},belt_speed=3", "--out", w / "p.json",
                                                  "--report", w / "sim"], "--report", "--trial"),
    ("record-save-reports-onto-replayed", lambda w: ["record", "--replay-reports", w / "reports.csv", "--out",
                                                     w / "new.csv", "--save-reports", w / "reports.csv"],
     "--save-reports", "--replay-reports"),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_an_output_that_is_an_input_is_refused(case, w, capsys):
    _, argv, option, source = case
    before = digest(w)
    code, out, err = run_cli(argv(w), capsys)
    assert code == 2, (code, out, err)
    assert "Traceback" not in err
    assert option in err and source in err and "the same file" in err, err
    assert digest(w) == before


def test_a_report_without_report_data_names_its_file(w, capsys):
    code, _, err = run_cli(["report", w / "good.json", "--out", w / "rep"], capsys)
    assert code == 2 and "good.json" in err and "gaitfit fit" in err and not (w / "rep").exists(), err


def test_an_output_folder_may_hold_inputs_but_never_replaces_one(w, capsys):
    """An output folder may hold inputs (a report beside its profile); writing one of its entries over
    an input is refused before anything in the folder changes."""
    from gaitfit.errors import InputError
    from gaitfit import path_guard
    from gaitfit.atomic import atomic_folder
    rep = w / "rep"
    rep.mkdir()
    (rep / "summary.txt").write_text("the input\n")
    (rep / "other.txt").write_text("kept\n")
    path_guard.clear_inputs()
    path_guard.add_input(rep / "summary.txt", "profile")
    try:
        with pytest.raises(InputError, match="summary.txt.*is the input profile"):
            with atomic_folder(rep) as tmp:
                (tmp / "fig.png").write_text("new")
                (tmp / "summary.txt").write_text("new")
    finally:
        path_guard.clear_inputs()
    assert sorted(p.name for p in rep.iterdir()) == ["other.txt", "summary.txt"]
    assert (rep / "summary.txt").read_text() == "the input\n"
    assert not list(w.glob(".rep.gaitfit-*"))


def test_a_report_folder_is_written_whole_and_never_mixed(w, tmp_path, capsys, monkeypatch):
    from gaitfit.atomic import FILE_LIST, atomic_folder
    out = tmp_path / "f"
    with atomic_folder(out) as tmp:                # a first run: a.png, b.png
        (tmp / "a.png").write_text("1")
        (tmp / "b.png").write_text("1")
    (out / "mine.txt").write_text("the user's")
    with pytest.raises(KeyboardInterrupt):          # an interrupted run changes nothing
        with atomic_folder(out) as tmp:
            (tmp / "a.png").write_text("2")
            raise KeyboardInterrupt
    assert (out / "a.png").read_text() == "1" and (out / "b.png").exists()
    with atomic_folder(out) as tmp:                # a second run writes a.png and c.png: b.png is the first run's
        (tmp / "a.png").write_text("3")
        (tmp / "c.png").write_text("3")
    assert sorted(p.name for p in out.iterdir()) == sorted([FILE_LIST, "a.png", "c.png", "mine.txt"])
    assert (out / "a.png").read_text() == "3" and (out / "mine.txt").read_text() == "the user's"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_an_untrusted_fit_keeps_the_previous_profile_and_report(w, capsys):
    from gaitfit.commands.fit import _write_results
    from gaitfit.io.profile_file import load_profile
    old_profile = (w / "good.json").read_text()
    profile = load_profile(w / "good.json")
    args = types.SimpleNamespace(out=str(w / "good.json"), report=None)
    kept = _write_results(args, profile, trusted=False)
    assert kept == [(str(w / "good.json"), w / "good.previous.json")]
    assert (w / "good.previous.json").read_text() == old_profile
    kept = _write_results(args, profile, trusted=False)          # a second untrusted run keeps both
    assert kept[0][1] == w / "good.previous-2.json" and (w / "good.previous.json").read_text() == old_profile
    kept = _write_results(args, profile, trusted=True)           # a trusted one replaces, as asked
    assert kept == [] and not (w / "good.previous-3.json").exists()


@pytest.mark.parametrize("name", ["..", ".", "../escape", "a/b", "a\\\\b", "", "nul\\u0000x", ".hidden", "CON", "com1.txt",
                                  "trailing.", "x" * 101])
def test_a_runner_name_is_never_a_path(name, w, capsys):
    (w / "m.toml").write_text('format = "gaitfit-manifest"\nformat_version = 1\n[[runner]]\n'
                              f'name = "{name}"\ntrials = ["sim/markers2d.csv,belt_speed=3"]\n')
    before = sorted(p.name for p in w.iterdir())
    code, out, err = run_cli(["batch", w / "m.toml", "--out", w / "b"], capsys)
    assert code == 2 and "m.toml" in err and "runner name" in err and "Traceback" not in err, err
    made = set(p.name for p in w.iterdir()) - set(before)
    assert made <= {"b"} and not ((w / "b").exists() and any((w / "b").iterdir()))
    assert not (w.parent / "escape").exists() and not (w / "runners").exists()


def test_runner_dir_refuses_a_path_even_past_the_manifest():
    from gaitfit.batch._worker import runner_dir
    from gaitfit.errors import InputError
    assert runner_dir("/o", "r0001") == Path("/o/runners/r0001")
    with pytest.raises(InputError, match="runner name"):
        runner_dir("/o", "..")


def test_a_scheduler_with_nothing_listening_is_a_clean_error(w, capsys):
    import socket
    with socket.socket() as s:               # a port nothing listens on: bound, never listened
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        (w / "m.toml").write_text('format = "gaitfit-manifest"\nformat_version = 1\n[[runner]]\n'
                                  'name = "r1"\ntrials = ["sim/markers2d.csv,belt_speed=3"]\n')
        code, out, err = run_cli(["batch", w / "m.toml", "--out", w / "b", "--scheduler", f"tcp://127.0.0.1:{port}"],
                                 capsys)
    assert code == 2 and f"--scheduler tcp://127.0.0.1:{port}" in err and "no Dask scheduler" in err, err
    assert len(err.strip().splitlines()) == 1


# the audit's cases (a new user's inputs beyond the issue's): each error names the option or file
@pytest.mark.parametrize("argv, needles", [
    (["fit", "--trial", "", "--out", "{w}/p.json"], ["--trial ''", "marker file"]),
    (["fit", "--trial", "{w}/sim/markers2d.csv,pulses=", "--out", "{w}/p.json"], ["pulses= needs a value"]),
    (["simulate", "--speed", "3", "--out", ""], ["--out ''", "empty path"]),
    (["batch", "{w}/one.toml", "--out", "{w}/b", "--scheduler", "garbage"], ["--scheduler garbage", "tcp://HOST:PORT"]),
], ids=["fit-empty-trial", "fit-empty-pulses-value", "simulate-empty-out", "batch-scheduler-not-an-address"])
def test_audit_errors_name_their_option(argv, needles, w, capsys):
    (w / "one.toml").write_text('format = "gaitfit-manifest"\nformat_version = 1\n[[runner]]\nname = "r1"\n'
                                'trials = ["sim/markers2d.csv,belt_speed=3"]\n')
    code, _, err = run_cli([a.format(w=w) for a in argv], capsys)
    assert code == 2 and "Traceback" not in err, err
    for n in needles:
        assert n in err, (n, err)
