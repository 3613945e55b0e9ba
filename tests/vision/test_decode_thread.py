"""The reader thread of track_video: bounded, joined on every exit, errors raised where the frames are used."""
import threading
from contextlib import closing

import numpy as np
import pytest

from gaitfit.vision.pipeline import _decoded


class _FakeReader:
    """Frames 0..n-1 (each a tiny array holding its index); raises `fail` after `fail_at` frames."""

    def __init__(self, n, fail_at=None, fail=None):
        self.n, self.fail_at, self.fail, self.made = n, fail_at, fail, 0

    def __iter__(self):
        for k in range(self.n):
            if k == self.fail_at:
                raise self.fail
            self.made += 1
            yield np.full(2, k)


def _decode_threads():
    return [t for t in threading.enumerate() if t.name == "gaitfit-decode"]


def test_all_frames_arrive_in_order_and_the_thread_ends():
    got = [int(f[0]) for f in _decoded(_FakeReader(50))]
    assert got == list(range(50))
    assert not _decode_threads()


def test_a_reader_error_reaches_the_consumer():
    with pytest.raises(OSError, match="disk gone"):
        list(_decoded(_FakeReader(50, fail_at=7, fail=OSError("disk gone"))))
    assert not _decode_threads()


def test_leaving_early_stops_and_joins_the_thread_and_bounds_the_read_ahead():
    reader = _FakeReader(10_000)
    with pytest.raises(KeyboardInterrupt):
        with closing(_decoded(reader, depth=4)) as frames:
            for k, _ in enumerate(frames):
                if k == 20:
                    raise KeyboardInterrupt
    assert not _decode_threads()
    assert reader.made <= 20 + 1 + 4 + 2          # consumed + the one in hand + the queue + one being put
