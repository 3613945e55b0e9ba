"""Contract tests, parametrised over every registered law form (gaitfit.model.laws.LAW_FORMS),
file reader (gaitfit.io.formats.READERS) and replay writer (gaitfit.export.writers.WRITERS), so a
new one is tested the day it is written; the last tests add a toy of each (one class, or one
class and one registry line) and show the same checks pick it up.

Law forms: constrain(unconstrain(form)) is the form; float, JAX-array and jitted evaluation
agree (one named tolerance); a profile holding the form survives the profile file. Readers: a file
their writer wrote reads back the same tracks, no other format of the kind claims it. Writers: a
short replay lands in a non-empty file of the writer's suffix.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.export.writers import WRITERS, FrameWriter, register_writer, write_frames
from gaitfit.io.formats import READERS, FileFormat, formats, register_reader, sniff
from gaitfit.model.laws import LAW_FORMS, AbstractStrideLaw, AbstractTimingLaw, GaitLaws
from gaitfit.model.tracks import MarkerTracks

RTOL = 1e-9           # float vs JAX vs jit: the same arithmetic in float64
V_R = (0.6, 1.0, 1.7)


def _mean(cls, role: str) -> dict:
    return cls.prior_mean[role] if role in cls.prior_mean else cls.prior_mean


def _evaluate(form, v_r, as_array):
    x = jnp.asarray if as_array else float
    if isinstance(form, AbstractStrideLaw):
        return form(x(v_r))
    return form(x(0.8 / v_r ** 0.3), x(1.0), x(v_r), support_s=x(0.25))


def law_form_contract(cls, tmp_path) -> None:
    for role in cls.roles:
        form = cls.from_coefficients(_mean(cls, role))
        back = form.unconstrain().constrain()
        for k, v in form.coefficients().items():
            assert float(getattr(back, k)) == pytest.approx(float(v), rel=RTOL), (cls.name, role, k)
        for v in V_R:
            plain = float(_evaluate(form, v, False))
            assert np.isfinite(plain)
            assert float(_evaluate(form, v, True)) == pytest.approx(plain, rel=RTOL)
            assert float(jax.jit(lambda f, s: _evaluate(f, s, True))(form, v)) == pytest.approx(plain, rel=RTOL)
    _profile_round_trip(cls, tmp_path)


def _profile_round_trip(cls, tmp_path) -> None:
    from gaitfit.io.profile_file import load_profile, save_profile
    from gaitfit.model.profile import paper_default_profile
    base = paper_default_profile()
    role = cls.roles[-1]
    laws = base.laws.replace(**{role: cls.from_coefficients(_mean(cls, role))})
    p = dataclasses.replace(base, laws=laws)
    back = load_profile(save_profile(tmp_path / f"{cls.name}.json", p))
    assert back.laws.form_names() == laws.form_names()
    for k, v in laws.coefficients().items():
        assert float(back.laws.coefficients()[k]) == pytest.approx(float(v), rel=1e-12), (cls.name, k)


def _tracks(dim: int = 3) -> MarkerTracks:
    t = np.arange(12) / 100.0
    rng = np.random.default_rng(5)
    pos = 0.5 + rng.uniform(-0.4, 0.4, (12, 3, dim))
    return MarkerTracks(t, pos, ("RHEE", "RTOE", "LHEE"), 100.0)


def _written(fmt: FileFormat, tmp_path):
    suffix = fmt.suffixes[0] if fmt.suffixes else ".csv"
    return fmt.write(tmp_path / f"{fmt.kind}-{fmt.name}{suffix}", _tracks())


def reader_contract(fmt: FileFormat, tmp_path) -> None:
    if fmt.write is None or fmt.kind != "markers":
        pytest.skip(f"{fmt.kind}/{fmt.name}: no marker writer to round-trip against")
    path = _written(fmt, tmp_path)
    assert sniff(path, fmt.kind) is fmt
    others = [f for f in formats(fmt.kind) if f is not fmt and not f.fallback]
    assert [f.name for f in others if f.starts(path.read_bytes()[:512])] == []
    got, want = fmt.read(path), _tracks()
    assert tuple(got.names) == want.names
    np.testing.assert_allclose(got.times_s, want.times_s, atol=1e-6)
    np.testing.assert_allclose(got.positions_m, want.positions_m, atol=1e-4)    # C3D stores float32 mm


@pytest.fixture(scope="module")
def replay():
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.model.pulses import PulseLog
    from gaitfit.runtime.render import replay_frames
    profile = paper_default_profile()
    n = 150
    log = PulseLog(np.arange(n), np.arange(n) * 0.01 / 3.0, 0.01, {}, ())
    stream, _ = replay_frames([profile], log, fps=20.0)
    return profile, list(stream)


def writer_contract(writer: FrameWriter, replay, tmp_path) -> None:
    profile, frames = replay
    assert writer.suffix == writer.suffix.lower() and writer.suffix.startswith(".")
    out = tmp_path / f"replay{writer.suffix}"
    written = write_frames(out, iter(frames), [profile], [profile.name], 20.0)
    path = written[0] if writer.animation else written
    assert path == out and out.stat().st_size > 0


@pytest.mark.parametrize("name", sorted(LAW_FORMS))
def test_every_law_form_keeps_the_contract(name, tmp_path):
    law_form_contract(LAW_FORMS[name], tmp_path)


@pytest.mark.parametrize("fmt", READERS, ids=lambda f: f"{f.kind}-{f.name}")
def test_every_reader_keeps_the_contract(fmt, tmp_path):
    reader_contract(fmt, tmp_path)


@pytest.mark.parametrize("suffix", sorted(WRITERS))
def test_every_writer_keeps_the_contract(suffix, replay, tmp_path):
    writer_contract(WRITERS[suffix], replay, tmp_path)


def test_the_video_tracks_signature_is_the_writers():
    from gaitfit.io.formats import VIDEO_TRACKS_MAGIC
    from gaitfit.io.video_tracks import MAGIC
    assert VIDEO_TRACKS_MAGIC == MAGIC


# --- toys: one class (a law form registers itself by its `name`) or one class + one registry line;
# registered for one test only, so the rest of the suite sees the real registries


def _toy_read(path):
    lines = path.read_text().splitlines()[1:]
    rows = np.array([[float(x) for x in ln.split()] for ln in lines])
    return MarkerTracks(rows[:, 0], rows[:, 1:].reshape(len(rows), -1, 3), ("RHEE", "RTOE", "LHEE"), 100.0)


def _toy_write(path, tracks):
    rows = np.column_stack([tracks.times_s, tracks.positions_m.reshape(tracks.n_frames, -1)])
    path.write_text("# toy markers\n" + "\n".join(" ".join(f"{x:.9f}" for x in r) for r in rows) + "\n")
    return path


def _toy_frames(out, stream, profiles, labels, fps, export):
    out.write_text("".join(f"{frames[0].t_s:.4f}\n" for frames in stream))
    return out


def _define_toy_forms():
    """Defining a form class registers it (AbstractLawForm.__init_subclass__ files it by `name`)."""
    class ToyLinearStride(AbstractStrideLaw):
        """A toy eq-1 form: L = p + q V_R."""
        name = "toy_linear_stride"
        prior_mean = {"p": 1.2, "q": 0.6}
        prior_sd = {"p": 0.2, "q": 0.5}
        internal_names = ("p", "q")
        p: jax.Array
        q: jax.Array

        def __call__(self, v_r):
            return self.p + self.q * v_r


    class ToyShareOfCycle(AbstractTimingLaw):
        """A toy eq 3-4 form: a duration that is a constant share of the cycle."""
        name = "toy_share_of_cycle"
        prior_mean = {"support": {"share": 0.2}, "flight": {"share": 0.15}}
        prior_sd = {"share": 0.05}
        internal_names = ("share",)
        share: jax.Array

        def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
            return self.share * cycle_s

    return ToyLinearStride, ToyShareOfCycle


@pytest.fixture
def toys():
    forms = _define_toy_forms()
    reader = register_reader(FileFormat("markers", "toy", lambda head: head.startswith(b"# toy markers"),
                                        _toy_read, (".toy",), _toy_write))
    writer = register_writer(FrameWriter(".toytimes", "frame times", _toy_frames))
    yield {"forms": forms, "reader": reader, "writer": writer}
    READERS.remove(reader)
    WRITERS.pop(writer.suffix)
    for cls in forms:
        LAW_FORMS.pop(cls.name)


def test_a_toy_of_each_kind_is_picked_up_by_the_contracts(toys, replay, tmp_path):
    """Running the contracts over the registries as they stand checks the toys with the rest."""
    checked = set()
    for name, cls in LAW_FORMS.items():
        if cls in toys["forms"]:
            law_form_contract(cls, tmp_path)
            checked.add(name)
    for fmt in READERS:
        if fmt is toys["reader"]:
            reader_contract(fmt, tmp_path)
            checked.add("reader")
    for w in WRITERS.values():
        if w is toys["writer"]:
            writer_contract(w, replay, tmp_path)
            checked.add("writer")
    assert checked == {"toy_linear_stride", "toy_share_of_cycle", "reader", "writer"}
    stride_form = toys["forms"][0]
    toy_laws = GaitLaws(stride=stride_form.from_coefficients(stride_form.prior_mean))
    assert toy_laws.form_names()["stride"] == "toy_linear_stride"
    from gaitfit.fit import stride_forms
    from gaitfit.model.laws import forms_for
    assert "toy_linear_stride" in stride_forms() and "toy_linear_stride" not in forms_for("support")
    assert {"toy_share_of_cycle"} <= set(forms_for("support")) & set(forms_for("flight"))
