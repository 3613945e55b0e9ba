"""Any text given to the text readers gives tracks or an InputError, never another exception."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from gaitfit.errors import InputError
from gaitfit.io.rbds import load_rbds_forces, load_rbds_markers
from gaitfit.io.trc import load_trc, trc_text
from gaitfit.model.tracks import MarkerTracks

import numpy as np

_valid_trc = trc_text(MarkerTracks(times_s=np.arange(3) / 100.0, positions_m=np.ones((3, 2, 3)),
                                   names=("A", "B"), rate_hz=100.0))
_valid_rbds = "Time\tAX\tAY\tAZ\n0.0\t1\t2\t3\n0.007\t1\t\tNaN\n"
_valid_force = "Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy\n1\t0\t20\t0\t0\t0\t0\t0\n2\t0\t30\t0\t0\t0\t0\t0\n"

tokens = st.sampled_from(["\t", "\n", "\r\n", "", "1", "-2.5", "NaN", "x", "Time", "AX", "PathFileType", "mm", " "])


def _mutate(base: str):
    """The valid text with a slice replaced by random tokens (truncations, extra fields, junk)."""
    return st.tuples(st.integers(0, len(base)), st.integers(0, 40), st.lists(tokens, max_size=8)).map(
        lambda a: base[:a[0]] + "".join(a[2]) + base[a[0] + a[1]:])


@pytest.mark.parametrize("reader, base", [(load_trc, _valid_trc), (load_rbds_markers, _valid_rbds),
                                          (load_rbds_forces, _valid_force)])
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_files_read_or_raise_input_error(tmp_path, reader, base, data):
    text = data.draw(_mutate(base))
    p = tmp_path / "f.txt"
    p.write_text(text, encoding="utf-8")
    try:
        reader(p)
    except InputError as exc:
        assert str(p) in str(exc)
