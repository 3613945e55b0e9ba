"""`gaitfit demo` end to end on the embedded sample, in a temporary folder."""
import re

from gaitfit.cli import main
from gaitfit.laws import GaitLaws, gait_timing
from gaitfit.simulate import sample_runner


def test_demo_prints_paper_laws_and_writes_figure(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "stride.png").stat().st_size > 10_000
    runner = sample_runner(1)
    paper = gait_timing(GaitLaws(), 3.5, runner.body)
    row = re.search(r"3\.50 \| paper\s+([\d.]+)\s+([\d.]+)", out)
    assert row, out
    assert float(row.group(1)) == round(float(paper.stride_length_m), 3)
    assert float(row.group(2)) == round(float(paper.cycle_time_s), 3)
