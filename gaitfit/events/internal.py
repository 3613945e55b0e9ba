"""What tests and evaluation code need of gaitfit.events beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private modules."""
from gaitfit.events._belt_contact import STRIKE_FRACTION as STRIKE_FRACTION
from gaitfit.events._belt_contact import _smooth_velocity as smooth_velocity
from gaitfit.events._belt_contact import belt_strikes as belt_strikes
from gaitfit.events._belt_contact import replace_strikes as replace_strikes
from gaitfit.events._gait import _assign_foot as assign_foot
from gaitfit.events._gait import _foot_points as foot_points
from gaitfit.events._gait import _sorted_events as sorted_events
from gaitfit.events._markers import HOLD_FRAMES as HOLD_FRAMES
from gaitfit.events._markers import _frac_cross as frac_cross

__all__ = [
    "STRIKE_FRACTION",
    "smooth_velocity",
    "belt_strikes",
    "replace_strikes",
    "assign_foot",
    "foot_points",
    "sorted_events",
    "HOLD_FRAMES",
    "frac_cross",
]
