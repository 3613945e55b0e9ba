"""The avatar runtime: the paper's pulse-driven keyframe + L-theta pipeline for one runner
profile, live from the treadmill or replayed from a pulse log (see docs/runtime.md)."""
from gaitfit.runtime.loop import render_offline as render_offline
from gaitfit.runtime.loop import render_realtime as render_realtime
from gaitfit.runtime.metrics import RunMetrics as RunMetrics
from gaitfit.runtime.model import RuntimeModel as RuntimeModel
from gaitfit.runtime.phase import PhaseSettings as PhaseSettings
from gaitfit.runtime.pipeline import MODES as MODES
from gaitfit.runtime.pipeline import Frame as Frame
from gaitfit.runtime.pipeline import Runtime as Runtime
from gaitfit.runtime.sources import log_events as log_events
