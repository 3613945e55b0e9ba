"""Manifests: TOML and CSV rows, relative paths, and errors that name the file and the runner."""
from __future__ import annotations

import pytest

from gaitfit.errors import InputError
from gaitfit.io.manifest import load_manifest, manifest_toml

SPEC = "a/v3/markers2d.csv,belt_speed=3,events=a/v3/events.csv"


def test_toml_round_trip_resolves_paths_and_merges_options(tmp_path):
    text = manifest_toml([{"name": "a", "trials": [SPEC], "height_m": 1.7, "sex": "F", "options": {"max_steps": 9}},
                          {"name": "b", "trials": [SPEC, SPEC], "static": "b/static.trc", "trust_belt_speed": True}], {"n_harmonics": 2})
    (tmp_path / "m.toml").write_text(text)
    a, b = load_manifest(tmp_path / "m.toml")
    assert a.trials == (f"{tmp_path}/a/v3/markers2d.csv,belt_speed=3,events={tmp_path}/a/v3/events.csv",)
    assert a.options == {"n_harmonics": 2, "max_steps": 9} and b.options == {"n_harmonics": 2}
    assert (a.height_m, a.sex, b.sex, b.height_m) == (1.7, "F", None, None)
    assert b.static == f"{tmp_path}/b/static.trc" and len(b.trials) == 2
    assert b.trust_belt_speed and not a.trust_belt_speed


def test_csv_manifest(tmp_path):
    (tmp_path / "m.csv").write_text(f'name,trials,height_m,sex,options\nr1,"{SPEC};{SPEC}",1.81,M,max_steps=5;robust_loss=huber\n')
    (r,) = load_manifest(tmp_path / "m.csv")
    assert r.name == "r1" and len(r.trials) == 2 and r.height_m == 1.81 and r.sex == "M"
    assert r.options == {"max_steps": 5, "robust_loss": "huber"}


@pytest.mark.parametrize("body, needle", [
    ('[[runner]]\nname = "a"\ntrials = []\n', "non-empty list"),
    ('[[runner]]\nname = "a"\ntrials = ["x.csv"]\n[[runner]]\nname = "a"\ntrials = ["y.csv"]\n', "appears twice"),
    ('[[runner]]\nname = "a"\ntrials = ["x.csv"]\nsex = "X"\n', "sex should be"),
    ('[[runner]]\nname = "a"\ntrials = ["x.csv"]\nheight_m = 175\n', "height_m should be"),
    ('[[runner]\nname = "a"\n', "not valid TOML"),
    ('format = "other"\n', "expected format"),
    ('[options]\n', "lists no runners"),
])
def test_bad_manifests_say_what_is_wrong(tmp_path, body, needle):
    (tmp_path / "m.toml").write_text(body)
    with pytest.raises(InputError, match=needle) as e:
        load_manifest(tmp_path / "m.toml")
    assert "m.toml" in str(e.value)


def test_csv_without_trials_column(tmp_path):
    (tmp_path / "m.csv").write_text("name,height_m\nr1,1.8\n")
    with pytest.raises(InputError, match=r"m.csv, line 1: .*lacks \['trials'\]"):
        load_manifest(tmp_path / "m.csv")


def test_auto_forms_are_left_to_each_runner(tmp_path):
    from gaitfit.batch import input_hash
    from gaitfit.batch.internal import runner_settings
    from gaitfit.fit import FitSettings
    rows = [{"name": n, "trials": [SPEC], "options": o} for n, o in
            (("a", {"timing_form": "auto"}), ("b", {"timing_form": "linear_in_cycle"}),
             ("c", {"law_form": "auto", "timing_form": "inverse_speed+step_closure"}), ("d", {"timing_form": "cubic"}))]
    (tmp_path / "m.toml").write_text(manifest_toml(rows, {}))
    a, b, c, d = load_manifest(tmp_path / "m.toml")
    sa, auto_a = runner_settings(a)
    assert auto_a == ("timing_form",) and sa == FitSettings()              # the rest as given; the form chosen later
    sc, auto_c = runner_settings(c)
    assert auto_c == ("law_form",) and sc.timing_form == "inverse_speed+step_closure"
    b_as_a = type(b)(**{**b.__dict__, "name": "a"})
    assert input_hash(a) != input_hash(b_as_a)                            # "auto" is not the default form: refit
    with pytest.raises(InputError, match="runner d: options.*timing_form = 'cubic'"):
        runner_settings(d)


@pytest.mark.parametrize("status, kept", [("ok", True), ("max_steps", True), ("lack_of_fit", True),
                                          ("failed", False), ("error", False)])
def test_a_resumed_batch_keeps_every_fit_that_ran_to_its_end(tmp_path, status, kept):
    """finished_row: a stored runner with unchanged inputs is skipped when its fit ran to its end, a
    lack_of_fit one included (its fit is deterministic: refitting gives the same answer); a failed
    or crashed one is fitted again; another input hash always is."""
    import json
    from gaitfit.batch.internal import PROFILE_FILE, RESULT_FILE, finished_row, runner_dir
    d = runner_dir(tmp_path, "r1")
    d.mkdir(parents=True)
    (d / RESULT_FILE).write_text(json.dumps({"runner": "r1", "status": status, "input_hash": "abc"}))
    (d / PROFILE_FILE).write_text("{}")
    assert (finished_row(tmp_path, "r1", "abc") is not None) == kept
    assert finished_row(tmp_path, "r1", "other") is None


def test_defaults_form_options_name_themselves_in_their_errors():
    """gaitfit defaults --law-form / --timing-form: a bad value is an error naming the option and what
    it allows (not the fit setting it is read as)."""
    from gaitfit.commands.defaults import chosen_forms
    for args, needles in (((None, "bad"), ("--timing-form 'bad'", "inverse_speed+step_closure")),
                          (("bad", None), ("--law-form 'bad'", "power"))):
        with pytest.raises(InputError) as err:
            chosen_forms(*args)
        assert all(n in str(err.value) for n in needles) and "fit settings" not in str(err.value)
    assert chosen_forms("power", "inverse_speed+step_closure") == {"stride": "power", "support": "inverse_speed",
                                                                   "flight": "step_closure"}
