"""Gait events from treadmill forces or foot markers, and the per-stride table (pure numpy).

`detect_events(tracks, markerset=..., belt_speed_mps=..., forces=None) -> GaitEvents`,
`stride_table(events) -> StrideTable` (rows and `.summary()`), and
`compare_events(test, reference)` for marker-vs-force agreement, `sole_events(...)` (contacts
of each foot's sole placed from the static trial; the default where the marker set has sole
markers), `is_overground(tracks)` (the body travels over a still ground),
`belt_speed_from_markers(tracks, markerset=...)` and `check_belt_speed(given, estimate, ...)`.
"""
from gaitfit.events._belt import BeltSpeedEstimate as BeltSpeedEstimate
from gaitfit.events._belt import belt_speed_from_markers as belt_speed_from_markers
from gaitfit.events._belt import check_belt_speed as check_belt_speed
from gaitfit.events._compare import AGREEMENT_TOL_S as AGREEMENT_TOL_S
from gaitfit.events._compare import compare_events as compare_events
from gaitfit.events._forces import FORCE_THRESHOLD_N as FORCE_THRESHOLD_N
from gaitfit.events._forces import TreadmillForces as TreadmillForces
from gaitfit.events._forces import force_contacts as force_contacts
from gaitfit.events._quality import EventQuality as EventQuality
from gaitfit.events._quality import event_quality as event_quality
from gaitfit.events._quality import quality_floor_s as quality_floor_s
from gaitfit.events._ground import TRAVEL_MIN_MPS as TRAVEL_MIN_MPS
from gaitfit.events._ground import body_travel_mps as body_travel_mps
from gaitfit.events._ground import is_overground as is_overground
from gaitfit.events._detect import detect_events as detect_events
from gaitfit.events._detect import resolve_marker_method as resolve_marker_method
from gaitfit.events._gait import DEFAULT_MARKER_METHOD as DEFAULT_MARKER_METHOD
from gaitfit.events._gait import MARKER_METHODS as MARKER_METHODS
from gaitfit.events._gait import GaitEvents as GaitEvents
from gaitfit.events._gait import force_events as force_events
from gaitfit.events._gait import marker_events as marker_events
from gaitfit.events._sole_events import sole_events as sole_events
from gaitfit.events._table import ROW_KEYS as ROW_KEYS
from gaitfit.events._table import SUMMARY_KEYS as SUMMARY_KEYS
from gaitfit.events._table import StrideTable as StrideTable
from gaitfit.events._table import stride_csv_text as stride_csv_text
from gaitfit.events._table import stride_table as stride_table
