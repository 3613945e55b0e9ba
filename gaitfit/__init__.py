"""gaitfit: personalise the pulse-driven running avatar of a treadmill simulator.

Importing the package is cheap: it imports neither JAX nor cv2, matplotlib or hid.
The pure JAX core lives in `gaitfit.model.laws`, `gaitfit.model.skeleton`, `gaitfit.model.angles`,
`gaitfit.model.motion` and `gaitfit.model.keyframes`; file, camera, device and plotting code
lives at the edges (`gaitfit.io`, `gaitfit.vision`, `gaitfit.hardware`,
`gaitfit.runtime`, `gaitfit.plots`).
"""

__version__ = "0.1.0"
