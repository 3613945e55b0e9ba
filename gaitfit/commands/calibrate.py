"""gaitfit calibrate: camera intrinsics from a checkerboard video, then the running plane in metres."""
from __future__ import annotations

HELP = "calibrate the camera (checkerboard video) and the running plane (checkerboard, ChArUco, 4+ or 2 points)"


def _board(text: str, square_m: float):
    from gaitfit.errors import InputError
    from gaitfit.vision.boards import Checkerboard
    try:
        cols, rows = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--board: expected inner corners COLSxROWS like 9x6, got {text!r}") from None
    if cols < 3 or rows < 3 or not square_m > 0:
        raise InputError(f"--board needs >= 3x3 inner corners and --square-m > 0, got {text}, {square_m}")
    return Checkerboard(cols, rows, square_m)


def _point(text: str):
    from gaitfit.errors import InputError
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 2:
        raise InputError(f"expected a point as U,V pixels, got {text!r}")
    return vals


def add_arguments(p):
    from gaitfit.checks import number_in
    sub = p.add_subparsers(dest="what", required=True, metavar="{intrinsics,plane}")
    a = sub.add_parser("intrinsics", help="focal length, principal point, distortion from a checkerboard video")
    a.add_argument("video")
    a.add_argument("--board", default="9x6", help="inner corners COLSxROWS (default 9x6)")
    a.add_argument("--square-m", type=number_in(0, 1, lo_open=True, unit="m"), default=0.05,
                   help="square size in metres (default 0.05)")
    a.add_argument("--every", type=number_in(1, 100000, kind=int), default=10, help="use every Nth frame (default 10)")
    a.add_argument("--out", required=True, help="calibration TOML to write")
    b = sub.add_parser("plane", help="add the running plane (metres) to a calibration TOML")
    b.add_argument("calibration", help="calibration TOML from `intrinsics` (updated in place unless --out)")
    g = b.add_mutually_exclusive_group(required=True)
    g.add_argument("--board-image", help="image or video whose first frame shows a checkerboard in the running plane")
    g.add_argument("--two-points", nargs=2, metavar="U,V", help="two pixels on a horizontal line, rear one first")
    g.add_argument("--points", help="CSV u_px,v_px,x_m,y_m with >= 4 points in the running plane")
    g.add_argument("--charuco-image", help="image or video whose first frame shows a ChArUco board in the plane")
    b.add_argument("--charuco", default="8x5", help="ChArUco squares COLSxROWS (default 8x5)")
    b.add_argument("--marker-m", type=number_in(0, 1, lo_open=True, unit="m"), default=0.075,
                   help="ChArUco marker size in metres (default 0.075)")
    b.add_argument("--dictionary", default="DICT_5X5_100", help="ArUco dictionary (default DICT_5X5_100)")
    b.add_argument("--distance-m", type=number_in(0, 100, lo_open=True, unit="m"),
                   help="distance between the two points (with --two-points)")
    b.add_argument("--board", default="9x6", help="inner corners COLSxROWS of --board-image")
    b.add_argument("--square-m", type=number_in(0, 1, lo_open=True, unit="m"), default=0.05, help="board square size in metres")
    b.add_argument("--out", help="write here instead of updating the calibration file")


def _frames(path, every: int):
    import cv2

    from gaitfit.vision.video import VideoReader
    with VideoReader(path) as r:
        for k, f in enumerate(r):
            if k % every == 0:
                yield cv2.cvtColor(f, cv2.COLOR_BGR2GRAY)


def _first_gray(path):
    import cv2

    from gaitfit.errors import InputError
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        img = next(_frames(path, 1), None)
    if img is None:
        raise InputError(f"{path}: no image or video frame could be read")
    return img


def _plane(args, calib):
    import numpy as np

    from gaitfit.errors import InputError
    from gaitfit.vision import calibration as vc
    if args.charuco_image:
        from gaitfit.vision.boards import Charuco
        cols, rows = _board(args.charuco, args.square_m).cols, _board(args.charuco, args.square_m).rows
        import cv2
        if not hasattr(cv2.aruco, args.dictionary):
            raise InputError(f"--dictionary: unknown ArUco dictionary {args.dictionary!r}")
        ch = Charuco(cols, rows, args.square_m, args.marker_m, args.dictionary)
        return vc.plane_from_charuco(calib.camera, _first_gray(args.charuco_image), ch), "charuco"
    if args.board_image:
        return vc.plane_from_board(calib.camera, _first_gray(args.board_image), _board(args.board, args.square_m)), "board"
    if args.two_points:
        if args.distance_m is None:
            raise InputError("--two-points needs --distance-m")
        p1, p2 = (_point(t) for t in args.two_points)
        return vc.plane_from_two_points(calib.camera, p1, p2, args.distance_m), "two-points"
    try:
        rows = np.loadtxt(args.points, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise InputError(f"{args.points}: expected CSV u_px,v_px,x_m,y_m with a header line: {exc}") from None
    if rows.shape[1] != 4:
        raise InputError(f"{args.points}: expected 4 columns u_px,v_px,x_m,y_m, found {rows.shape[1]}")
    return vc.plane_from_points(calib.camera, rows[:, :2], rows[:, 2:]), "points"


def run(args) -> int:
    from dataclasses import replace

    from gaitfit.atomic import check_output, check_outputs
    from gaitfit.path_guard import update_in_place
    from gaitfit.io.calibration import load_calibration, save_calibration
    from gaitfit.vision.calibration import calibrate_intrinsics
    from gaitfit.vision.video import VideoReader

    check_outputs(args, out=(".toml",))
    if args.what == "plane" and args.out is None:
        check_output(args.calibration, option="calibration", suffixes=(".toml",))
        update_in_place(args.calibration)   # documented: the plane is added to the calibration file itself
    if args.what == "intrinsics":
        with VideoReader(args.video) as r:
            size = (r.width_px, r.height_px)
        calib = calibrate_intrinsics(_frames(args.video, max(1, args.every)), _board(args.board, args.square_m), size)
        save_calibration(args.out, calib)
        c = calib.camera
        print(f"{calib.n_views} views: fx {c.fx_px:.2f} fy {c.fy_px:.2f} px, centre ({c.cx_px:.2f}, {c.cy_px:.2f}), "
              f"dist {[round(x, 5) for x in c.dist]}, reprojection RMS {calib.reprojection_rms_px:.3f} px -> {args.out}")
        return 0
    calib = load_calibration(args.calibration)
    h, method = _plane(args, calib)
    out = args.out or args.calibration
    save_calibration(out, replace(calib, plane_h=h, plane_method=method))
    print(f"running plane ({method}) -> {out}")
    return 0
