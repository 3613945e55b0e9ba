"""End to end: a fit on foot-marker events says its timing is not vouched for; the same fit on the
simulator's true events (a given events file) does not."""
from __future__ import annotations

import json

import pytest

from gaitfit.cli import main


@pytest.mark.slow
def test_markers_only_fit_flags_its_timing(tmp_path, capsys):
    assert main(["simulate", "--speed", "3.0", "--duration", "4", "--seed", "16", "--out", str(tmp_path / "sim")]) == 0
    sim = tmp_path / "sim"
    capsys.readouterr()
    assert main(["fit", "--trial", f"{sim / 'markers2d.csv'},belt_speed=3.0", "--out", str(tmp_path / "m.json"),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["timing_vouched"] is False and "timing not vouched for" in out["message"]
    t = out["trials"][0]
    assert t["events_vouched"] is False and "belt events" in t["events_caveat"] and "no sole point" in t["events_caveat"]
    fit = json.loads((tmp_path / "m.json").read_text())["fit"]          # the profile keeps the flag
    assert fit["timing_vouched"] is False and fit["trials"][0]["events_vouched"] is False
    assert main(["fit", "--trial", f"{sim / 'markers2d.csv'},belt_speed=3.0,events={sim / 'events.csv'}",
                 "--out", str(tmp_path / "e.json"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["timing_vouched"] is True and "not vouched" not in out["message"]
