"""Pulse log files: round trips, the streaming writer, truncated and corrupt files."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.io.pulselog import PulseLogWriter, load_pulse_log, save_pulse_log
from gaitfit.model.pulses import PulseGap, PulseLog

HEADER = "# gaitfit pulse log\n# format_version = 1\n# delta_s_m = 0.01\nseq,t_s\n"


def _log(n=50, delta=0.01):
    t = np.arange(n) * 0.0033 + 0.5
    return PulseLog(np.arange(n), t, delta, meta={"device": {"vendor_id": 1, "serial_number": "x"}, "clock": "monotonic"})


def test_round_trip_keeps_rows_meta_and_gaps(tmp_path):
    log = _log()
    log = PulseLog(log.seq, log.t_s, log.delta_s_m, meta=log.meta, gaps=[PulseGap(9, 0.53, 0.9, "unplugged")])
    back = load_pulse_log(save_pulse_log(tmp_path / "a.csv", log))
    np.testing.assert_array_equal(back.seq, log.seq)
    np.testing.assert_allclose(back.t_s, log.t_s, atol=1e-9)
    assert back.delta_s_m == 0.01 and back.meta["device"] == log.meta["device"] and back.gaps == log.gaps
    assert back.notes == ()                       # clean: has its end record, nothing repaired


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 5), st.floats(0, 0.05)), max_size=60),
       st.floats(1e-4, 1.0), st.integers(0, 10**6))
def test_round_trip_any_increasing_log(tmp_path_factory, steps, delta, start):
    seq = start + np.cumsum([0] + [s for s, _ in steps])
    t = np.cumsum([0.0] + [d for _, d in steps])
    path = tmp_path_factory.mktemp("rt") / "p.csv"
    back = load_pulse_log(save_pulse_log(path, PulseLog(seq, t, delta)))
    np.testing.assert_array_equal(back.seq, seq)
    np.testing.assert_allclose(back.t_s, t, atol=1e-9)
    assert back.delta_s_m == delta


def test_writer_appends_and_each_write_is_on_disk_at_once(tmp_path):
    path = tmp_path / "live.csv"
    w = PulseLogWriter(path, delta_s_m=0.01, meta={"device": "fake"})
    assert w.write([0, 1, 2], [0.0, 0.1, 0.2]) == 3
    w.mark_gap(0.25, 1.0, "unplugged")
    w.write([5], [1.1])
    seen = load_pulse_log(path)                   # read while still open: everything acknowledged is there
    assert seen.seq.tolist() == [0, 1, 2, 5] and seen.gaps == (PulseGap(2, 0.25, 1.0, "unplugged"),)
    assert any("did not stop cleanly" in n for n in seen.notes)
    w.close("stopped", pulses=6)
    done = load_pulse_log(path)
    assert done.meta["end"] == {"reason": "stopped", "pulses": 6} and done.notes == ()


def test_writer_refuses_out_of_order_rows_and_existing_files(tmp_path):
    w = PulseLogWriter(tmp_path / "w.csv", delta_s_m=0.01)
    w.write([3], [1.0])
    for seq, t in (([3], [1.1]), ([4], [0.9]), ([5, 5], [1.2, 1.3])):
        with pytest.raises(InputError, match="out of order"):
            w.write(seq, t)
    w.close()
    with pytest.raises(InputError, match="exists already"):
        PulseLogWriter(tmp_path / "w.csv", delta_s_m=0.01)


@pytest.mark.parametrize("cut", [1, 3, 7])
def test_truncated_last_line_is_dropped_with_a_note(tmp_path, cut):
    full = HEADER + "0,0.000000000\n1,0.003300000\n2,0.006600000\n"
    path = tmp_path / "t.csv"
    path.write_text(full[:-cut])                  # killed while writing the last row
    log = load_pulse_log(path)
    assert log.seq.tolist() == [0, 1]
    assert any("line 7: truncated last line dropped" in n for n in log.notes)


@pytest.mark.parametrize("line, message", [
    ("3,abc", "line 8: expected a row 'seq,t_s'"),
    ("3", "line 8: expected a row 'seq,t_s'"),
    ("3,0.1,9", "line 8: expected a row 'seq,t_s'"),
    ("3.5,0.1", "line 8: expected a row 'seq,t_s'"),
    ("3,nan", "line 8: timestamp must be finite"),
    ("1,0.5", "line 8: seq 1 after seq 2 on line 7"),
    ("3,0.001", "line 8: non-monotonic timestamp"),
    ("# gap = {\"after_seq\": 2}", "line 8: gap record must have keys"),
    ("# gap = {\"after_seq\": 1, \"t_start_s\": 0, \"t_end_s\": 1, \"reason\": \"x\"}", "line 8: gap after_seq 1"),
    ("# gap = not json", "line 8: value of 'gap' is not JSON"),
])
def test_corrupt_rows_name_the_line_and_the_problem(tmp_path, line, message):
    path = tmp_path / "c.csv"
    path.write_text(HEADER + "0,0.0\n1,0.0033\n2,0.0066\n" + line + "\n4,0.02\n")
    with pytest.raises(InputError, match=message):
        load_pulse_log(path)


@pytest.mark.parametrize("text, message", [
    ("", "line 1: expected '# gaitfit pulse log', found an empty file"),
    ("seq,t_s\n0,0\n", "line 1: expected '# gaitfit pulse log'"),
    ("# gaitfit pulse log\n# format_version = 1\n", "line 3: expected column header 'seq,t_s', found the end"),
    ("# gaitfit pulse log\n# format_version = 1\nseq,t_s\n", "'delta_s_m' must be a number > 0"),
    ("# gaitfit pulse log\n# format_version = 9\n# delta_s_m = 0.01\nseq,t_s\n", "'format_version' must be"),
    ("# gaitfit pulse log\n# format_version = 1\n# delta_s_m = -1\nseq,t_s\n", "'delta_s_m' must be a number > 0"),
    ("# gaitfit pulse log\n# oops\n", "line 2: expected '# key = <JSON value>'"),
    (HEADER + "0,0\n# end = {}\n1,0.1\n", "line 7: row after the '# end' record"),
    (HEADER + "0,0\n\xff\n", None),
])
def test_corrupt_headers_are_rejected(tmp_path, text, message):
    path = tmp_path / "h.csv"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(InputError, match=message or "line 6: expected UTF-8 text"):
        load_pulse_log(path)


def test_duplicated_rows_are_dropped_and_reported(tmp_path):
    path = tmp_path / "d.csv"
    path.write_text(HEADER + "0,0.0\n1,0.0033\n1,0.0033\n2,0.0066\n2,0.0070\n# end = {}\n")
    log = load_pulse_log(path)
    assert log.seq.tolist() == [0, 1, 2] and log.t_s.tolist() == [0.0, 0.0033, 0.0066]
    assert any("2 duplicated row(s)" in n for n in log.notes)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 39), st.sampled_from(["x", "1,", ",1", "1;0.2", "--", "1,0.1,0.2", "1e3,0.2", "# =", "#gap={"]))
def test_garbage_anywhere_in_the_body_is_an_error_at_its_line(tmp_path_factory, at, junk):
    rows = [f"{i},{i * 0.0033:.9f}" for i in range(40)]
    rows.insert(at, junk)
    path = tmp_path_factory.mktemp("g") / "g.csv"
    path.write_text(HEADER + "\n".join(rows) + "\n")
    with pytest.raises(InputError, match=f"line {at + 5}:"):
        load_pulse_log(path)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 10**6), st.booleans())
def test_a_file_cut_at_any_byte_keeps_every_complete_row(tmp_path_factory, cut_seed, with_end):
    rows = [(i, 0.0033 * i) for i in range(30)]
    path = tmp_path_factory.mktemp("cut") / "c.csv"
    w = PulseLogWriter(path, delta_s_m=0.01, meta={"device": "x"})
    for s, t in rows:
        w.write([s], [t])
    if with_end:
        w.close()
    data = path.read_bytes()
    header_len = data.index(b"seq,t_s\n") + len(b"seq,t_s\n")
    cut = header_len + cut_seed % (len(data) - header_len + 1)
    path.write_bytes(data[:cut])                                  # what a crash at that byte leaves
    log = load_pulse_log(path)
    complete = data[header_len:cut].count(b"\n")
    n_rows = min(complete, len(rows))
    assert log.seq.tolist() == [s for s, _ in rows[:n_rows]]
    assert (cut < len(data) and not data[:cut].endswith(b"\n")) == any("truncated" in n for n in log.notes)
