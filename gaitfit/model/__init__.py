"""The pure core: the paper's laws (eq 1-4), the
skeleton and its kinematics (eq 7-12), joint-angle conventions, motion over the gait cycle, keyframes
(eq 13-14), the planted stance foot, and the containers every stage passes on (MarkerTracks, PulseLog,
GaitStrides, MarkerSet, RunnerProfile). No files, no printing, no cv2 or matplotlib."""
