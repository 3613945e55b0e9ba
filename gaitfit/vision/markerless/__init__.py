"""Markerless side-view tracking: Google's BlazePose landmark models (Apache-2.0) run through cv2.dnn.

- `LandmarkModel(model="full"|"lite")`, `Roi`, `crop`, `decode`: mediapipe 0.10.14's landmark
  stage reproduced (`blazepose`), the region from the previous landmarks (`roi`);
- `PoseTracker`: frame-to-frame tracking with a start from a box or a pose-flag search (`tracker`).
cv2 is imported only inside functions.
"""
from gaitfit.vision.markerless.blazepose import LandmarkModel as LandmarkModel
from gaitfit.vision.markerless.blazepose import Landmarks as Landmarks
from gaitfit.vision.markerless.blazepose import Roi as Roi
from gaitfit.vision.markerless.blazepose import crop as crop
from gaitfit.vision.markerless.blazepose import decode as decode
from gaitfit.vision.markerless.roi import RoiFromLandmarks as RoiFromLandmarks
from gaitfit.vision.markerless.tracker import FrameResult as FrameResult
from gaitfit.vision.markerless.tracker import PoseTracker as PoseTracker
