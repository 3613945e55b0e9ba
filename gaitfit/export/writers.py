"""Every file a replay can write, behind one table: output suffix -> writer.

    .csv  pose stream, one row per frame (gaitfit.export.pose_csv)
    .bvh  humanoid animation, BVH (gaitfit.export.bvh)
    .glb  humanoid animation, glTF 2.0 binary (gaitfit.export.gltf)
    .mp4  stick-figure video, one or more runners side by side (gaitfit.plots.avatar; cv2 inside it)

A writer takes the frame stream (an iterable of frame tuples, one Frame per runner), the runners'
profiles and labels, the frame rate and the humanoid export options, and returns what it wrote: a
path, or (path, HumanoidAnimation) for an animation. A new output format is one FrameWriter and one
`register_writer` line; `gaitfit replay`, `gaitfit live` and the contract tests read the table.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from gaitfit.errors import InputError
from gaitfit.export.bvh import save_bvh
from gaitfit.export.gltf import save_glb
from gaitfit.export.humanoid import HumanoidOptions, pose_humanoid
from gaitfit.export.pose_csv import save_pose_csv
from gaitfit.plots.avatar import save_avatar_video
from gaitfit.runtime.model import RuntimeModel


@dataclass(frozen=True)
class FrameWriter:
    """One output format of a replay."""

    suffix: str                 # lower case, with the dot
    what: str                   # a few words for messages and docs
    write: Callable             # (out, stream, profiles, labels, fps, export) -> path | (path, animation)
    runners: int = 1            # how many runners it draws (0: any number)
    save_animation: Callable | None = None   # (out, HumanoidAnimation) -> path, for a humanoid animation

    @property
    def animation(self) -> bool:
        """Whether it writes a humanoid animation (and returns (path, HumanoidAnimation))."""
        return self.save_animation is not None


WRITERS: dict[str, FrameWriter] = {}


def register_writer(writer: FrameWriter) -> FrameWriter:
    """Add a writer to the table (a suffix is written by one writer)."""
    if writer.suffix != writer.suffix.lower() or not writer.suffix.startswith("."):
        raise ValueError(f"writer suffix {writer.suffix!r}: expected a lower-case suffix with its dot, e.g. '.bvh'")
    WRITERS[writer.suffix] = writer
    return writer


def output_suffixes() -> tuple[str, ...]:
    return tuple(WRITERS)


def animation_suffixes() -> tuple[str, ...]:
    return tuple(s for s, w in WRITERS.items() if w.animation)


def writer_for(out) -> FrameWriter:
    """The writer of a path's suffix, or InputError naming the path and the suffixes there are."""
    suffix = Path(out).suffix.lower()
    if suffix not in WRITERS:
        raise InputError(f"{out}: output must end in one of {output_suffixes()}")
    return WRITERS[suffix]


def write_frames(out, stream, profiles, labels, fps: float, export=None):
    """Write the frame stream to `out` with the writer of its suffix."""
    return writer_for(out).write(Path(out), stream, profiles, labels, fps, export)


def first_runner(stream):
    """The first runner's frames of a stream of frame tuples."""
    for frames in stream:
        yield frames[0]


def export_animation(out: Path, frames, profile, fps: float, export=None):
    """Pose the humanoid at one runner's frames and write it with the suffix's animation writer:
    (path, HumanoidAnimation)."""
    writer = writer_for(out)
    if not writer.animation:
        raise InputError(f"{out}: expected a path ending in one of {animation_suffixes()}")
    anim = pose_humanoid(frames, RuntimeModel.from_profile(profile), fps=fps, options=export or HumanoidOptions())
    return writer.save_animation(out, anim), anim


def _write_animation(out, stream, profiles, labels, fps, export):
    return export_animation(out, list(first_runner(stream)), profiles[0], fps, export)


def _write_pose_csv(out, stream, profiles, labels, fps, export):
    return save_pose_csv(out, first_runner(stream))


def _write_mp4(out, stream, profiles, labels, fps, export):
    return save_avatar_video(out, stream, labels=labels, heights_m=[float(p.skeleton.height_m) for p in profiles],
                             fps=fps)[0]


register_writer(FrameWriter(".mp4", "stick-figure video", _write_mp4, runners=0))
register_writer(FrameWriter(".bvh", "humanoid animation (BVH)", _write_animation, save_animation=save_bvh))
register_writer(FrameWriter(".glb", "humanoid animation (glTF binary)", _write_animation, save_animation=save_glb))
register_writer(FrameWriter(".csv", "pose stream CSV", _write_pose_csv))
