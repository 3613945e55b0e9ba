"""Every file format gaitfit reads, in one table: what a file of it starts with, its suffixes,
its reader and (where there is one) its writer.

    kind      name          first bytes                         suffixes   reader / writer
    markers   c3d           byte 2 = 0x50 (C3D's parameter key) .c3d       io.c3d
    markers   trc           PathFileType                        .trc       io.trc
    markers   rbds          Time<TAB>                                      io.rbds (reader only)
    markers   gaitfit-csv   # gaitfit markers                              io.markers_csv
    forces    c3d           byte 2 = 0x50                       .c3d       io.c3d_forces (plates)
    forces    mot           a header line `endheader`           .mot .sto  io.mot (OpenSim storage, reader only)
    forces    rbds          anything else (the rbds reader says what it expected)
    tracks    video-tracks  # gaitfit video tracks              .csv       io.video_tracks

`sniff(path, kind)` reads the first bytes once and returns the first format whose first bytes
match, else the one whose suffix matches, else None (the caller's message names what it
expected). A new format is one FileFormat and one `register_reader` line; the contract tests
(tests/core/test_contracts.py) round-trip every format that has a writer.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from gaitfit.errors import InputError
from gaitfit.io.c3d import load_c3d_markers, save_c3d_markers
from gaitfit.io.c3d_forces import load_c3d_plates
from gaitfit.io.mot import load_mot_forces
from gaitfit.io.markers_csv import MAGIC as MARKERS_CSV_MAGIC
from gaitfit.io.markers_csv import load_markers_csv, save_markers_csv
from gaitfit.io.rbds import load_rbds_forces, load_rbds_markers
from gaitfit.io.trc import load_trc, save_trc

HEAD_BYTES = 512
VIDEO_TRACKS_MAGIC = "# gaitfit video tracks"   # gaitfit.io.video_tracks.MAGIC (a test holds them equal)


@dataclass(frozen=True)
class FileFormat:
    """One readable file format of one kind of content."""

    kind: str                                   # "markers", "forces", "tracks"
    name: str
    starts: Callable[[bytes], bool]             # does a file starting with these bytes have this format?
    read: Callable                              # path -> the content (MarkerTracks, TreadmillForces, ...)
    suffixes: tuple[str, ...] = ()              # lower case, with the dot: where the first bytes do not tell
    write: Callable | None = None               # (path, content) -> path, where gaitfit writes the format
    fallback: bool = False                      # taken for any file no other format of its kind claims


READERS: list[FileFormat] = []


def register_reader(fmt: FileFormat) -> FileFormat:
    """Add a format to the table (sniffed in the order registered)."""
    if any(f.kind == fmt.kind and f.name == fmt.name for f in READERS):
        raise ValueError(f"format {fmt.kind}/{fmt.name} is registered already")
    READERS.append(fmt)
    return fmt


def formats(kind: str) -> list[FileFormat]:
    return [f for f in READERS if f.kind == kind]


def read_head(path, n: int = HEAD_BYTES) -> bytes:
    """The first n bytes of a file, or InputError naming it where it cannot be opened."""
    try:
        with open(path, "rb") as f:
            return f.read(n)
    except OSError as e:
        raise InputError(f"{path}: cannot read it ({e.strerror or e})") from None


def sniff(path, kind: str, *, head: bytes | None = None) -> FileFormat | None:
    """The format of a file of `kind`: by its first bytes, then its suffix, then a fallback format."""
    head = read_head(path) if head is None else head
    candidates = formats(kind)
    for f in candidates:
        if f.starts(head):
            return f
    suffix = Path(path).suffix.lower()
    for f in candidates:
        if suffix in f.suffixes:
            return f
    return next((f for f in candidates if f.fallback), None)


def is_format(path, kind: str, name: str) -> bool:
    """Whether the file's first bytes say it is `name` (no suffix fallback)."""
    fmt = next(f for f in formats(kind) if f.name == name)
    return fmt.starts(read_head(path))


def _c3d_key(head: bytes) -> bool:
    return len(head) >= 2 and head[1] == 0x50


def _mot_head(head: bytes) -> bool:
    """An OpenSim storage file: its free header ends with a line `endheader`."""
    return b"\nendheader" in head.lower()


def _starts_with(prefix: bytes) -> Callable[[bytes], bool]:
    def starts(head: bytes) -> bool:
        return head.startswith(prefix)
    return starts


def _register_builtin() -> None:
    register_reader(FileFormat("markers", "c3d", _c3d_key, load_c3d_markers, (".c3d",), save_c3d_markers))
    register_reader(FileFormat("markers", "trc", _starts_with(b"PathFileType"), load_trc, (".trc",), save_trc))
    register_reader(FileFormat("markers", "rbds", _starts_with(b"Time\t"), load_rbds_markers))
    register_reader(FileFormat("markers", "gaitfit-csv", _starts_with(MARKERS_CSV_MAGIC.encode()), load_markers_csv,
                               (), save_markers_csv))
    register_reader(FileFormat("forces", "c3d", _c3d_key, load_c3d_plates, (".c3d",)))
    register_reader(FileFormat("forces", "mot", _mot_head, load_mot_forces, (".mot", ".sto")))
    register_reader(FileFormat("forces", "rbds", _starts_with(b"Time\t"), load_rbds_forces, fallback=True))
    register_reader(FileFormat("tracks", "video-tracks", _starts_with(VIDEO_TRACKS_MAGIC.encode()), _load_video_tracks,
                               (), _save_video_tracks))


def _load_video_tracks(path):
    from gaitfit.io.video_tracks import load_video_tracks     # it imports the video tracker (cv2 at its edge)
    return load_video_tracks(path)


def _save_video_tracks(path, tracks):
    from gaitfit.io.video_tracks import save_video_tracks
    return save_video_tracks(path, tracks)


_register_builtin()
