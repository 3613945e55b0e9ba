"""One-call replays of a pulse log for one runner or two side by side: pose stream,
CSV, BVH, MP4 and the run's metrics (what `gaitfit replay` and `gaitfit demo` call)."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator, Sequence

from gaitfit.errors import InputError
from gaitfit.export.writers import animation_suffixes, output_suffixes, write_frames, writer_for
from gaitfit.model.profile import RunnerProfile
from gaitfit.model.pulses import PulseLog
from gaitfit.runtime.loop import render_offline, render_realtime, wall_clock_note
from gaitfit.runtime.metrics import RunMetrics
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.pipeline import DEFAULT_MODE, Frame, Runtime
from gaitfit.runtime.sources import PacedLog, log_events

DEFAULT_FPS = 60.0
OUTPUT_SUFFIXES = output_suffixes()        # the writer table's (gaitfit.export.writers)
ANIMATION_SUFFIXES = animation_suffixes()


def make_runtimes(profiles: Sequence[RunnerProfile], delta_s_m: float, *, mode: str = DEFAULT_MODE,
                  pin_feet: bool = False, pulses_per_keyframe: int = 1, **kw) -> list[Runtime]:
    """One Runtime per profile (kw: speed_settings, phase_settings, speed_window_s)."""
    return [Runtime(RuntimeModel.from_profile(p), delta_s_m=delta_s_m, mode=mode, pin_feet=pin_feet,
                    pulses_per_keyframe=pulses_per_keyframe, **kw) for p in profiles]


def replay_frames(profiles: Sequence[RunnerProfile], log: PulseLog, *, mode: str = DEFAULT_MODE,
                  fps: float = DEFAULT_FPS, pin_feet: bool = False, speedup: float | None = None,
                  pulses_per_keyframe: int = 1, keyframes_per_stride: int | None = None
                  ) -> tuple[Iterator[tuple[Frame, ...]], list[RunMetrics]]:
    """The pose stream (a generator of frame tuples, one Frame per profile) and its metrics.

    speedup None: offline, frames at n / fps of the log clock, as fast as possible.
    speedup K: paced at K times real time on the wall clock (K = 1: real time).
    """
    if log.t_s.size < 2:
        raise InputError(f"{log.source or 'pulse log'}: needs at least 2 pulses to replay, found {log.t_s.size}")
    runtimes = make_runtimes(profiles, log.delta_s_m, mode=mode, pin_feet=pin_feet,
                             pulses_per_keyframe=pulses_per_keyframe, keyframes_per_stride=keyframes_per_stride)
    t0 = float(log.t_s[0])
    if speedup is None:
        metrics = [RunMetrics(rt, clock="offline (log clock)") for rt in runtimes]
        return render_offline(runtimes, log_events(log), fps=fps, metrics=metrics), metrics
    metrics = [RunMetrics(rt, clock=wall_clock_note(speedup)) for rt in runtimes]
    shifted = PulseLog(log.seq, log.t_s - t0, log.delta_s_m, log.meta,
                       tuple(type(g)(g.after_seq, g.t_start_s - t0, g.t_end_s - t0, g.reason) for g in log.gaps))
    stream = render_realtime(runtimes, PacedLog(shifted, speedup=speedup), fps=fps, speedup=speedup,
                             duration_s=float(shifted.t_s[-1]), metrics=metrics)
    return stream, metrics


def replay_to_file(profile: RunnerProfile, log: PulseLog, out, *, mode: str = DEFAULT_MODE, fps: float = DEFAULT_FPS,
                   pin_feet: bool = False, speedup: float | None = None, pulses_per_keyframe: int = 1,
                   keyframes_per_stride: int | None = None, export=None) -> dict:
    """Replay one runner into out (.csv pose stream, .bvh or .glb humanoid animation, .mp4); returns the
    metrics summary (plus, for .bvh/.glb, "export": the floor-contact shift). export: HumanoidOptions."""
    out = Path(out)
    writer = writer_for(out)
    stream, metrics = replay_frames([profile], log, mode=mode, fps=fps, pin_feet=pin_feet, speedup=speedup,
                                    pulses_per_keyframe=pulses_per_keyframe, keyframes_per_stride=keyframes_per_stride)
    written = write_frames(out, stream, [profile], [profile.name], fps, export=export)
    summary = metrics[0].summary()
    if writer.animation:
        summary["export"] = export_summary(written[1])
    return summary


def export_summary(anim) -> dict:
    """What the animation export changed: the floor-contact shift of the body, its options."""
    shift, o, below = anim.floor_shift_m, anim.options, anim.foot_below_floor_m
    return {"floor_shift_m": {"min": float(shift.min()), "max": float(shift.max()), "mean": float(shift.mean())},
            "foot_below_floor": {"frames": int((below > 0).sum()), "max_m": float(below.max())},
            "naming": o.naming, "rest_pose": o.rest_pose, "units": o.units, "root_motion": o.root_motion,
            "floor_contact": o.floor_contact, "frames": anim.n_frames, "joints": len(anim.names)}


def render_side_by_side(profile_a: RunnerProfile, profile_b: RunnerProfile, log: PulseLog, out_mp4, *,
                        labels: Sequence[str] | None = None, fps: float = DEFAULT_FPS, mode: str = DEFAULT_MODE,
                        pin_feet: bool = False) -> tuple[Path, list[dict]]:
    """One MP4, two avatars driven by the same pulses (e.g. fitted runner beside the paper's default)."""
    labels = list(labels) if labels is not None else [profile_a.name, profile_b.name]
    stream, metrics = replay_frames([profile_a, profile_b], log, mode=mode, fps=fps, pin_feet=pin_feet)
    path = write_frames(Path(out_mp4), stream, [profile_a, profile_b], labels, fps)
    return path, [m.summary() for m in metrics]


def write_bvh(profile: RunnerProfile, log: PulseLog, out_bvh, *, fps: float = DEFAULT_FPS, mode: str = DEFAULT_MODE,
              pin_feet: bool = False, export=None) -> tuple[Path, dict]:
    """A humanoid BVH (or .glb) of one runner replaying a pulse log (gaitfit.export.humanoid, options `export`)."""
    out = Path(out_bvh)
    if out.suffix.lower() not in ANIMATION_SUFFIXES:
        raise InputError(f"{out}: expected a path ending in one of {ANIMATION_SUFFIXES}")
    summary = replay_to_file(profile, log, out, mode=mode, fps=fps, pin_feet=pin_feet, export=export)
    return out, summary
