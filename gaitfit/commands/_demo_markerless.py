"""`gaitfit demo`, markerless step: BlazePose on the shipped real clip (data/sports2d_walk), an overlay PNG."""
from __future__ import annotations

from pathlib import Path

CLIP = Path(__file__).resolve().parents[2] / "data" / "sports2d_walk" / "walk.mp4"


def step_markerless(out: Path, heading) -> None:
    import numpy as np

    from gaitfit.cli import main as cli
    from gaitfit.io.video_tracks import load_video_markerset, load_video_tracks
    from gaitfit.vision.markerless.overlay import save_overlay_frame
    heading("2b. Markerless: 2 s of a real clip (two people walking in side view, BSD-3 Sports2D), "
            "tracked with BlazePose (full) through OpenCV, no markers:")
    tracks_csv = out / "markerless.tracks.csv"
    argv = ["track", str(CLIP), "--markerless", "--out", str(tracks_csv)]
    if cli(argv) != 0:
        raise RuntimeError(f"gaitfit {' '.join(argv)} failed")
    tracks = load_video_tracks(tracks_csv)
    png = save_overlay_frame(CLIP, tracks, load_video_markerset("video_markerless").links, out / "markerless_overlay.png")
    seen = np.isfinite(tracks.pixels[..., 0]).any(axis=1).mean()
    print(f"   a pose in {100 * seen:.0f}% of the frames; overlay frame for a person to check: {png}")
