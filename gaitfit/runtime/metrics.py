"""What a run reports: pulse-to-keyframe and pulse-to-frame latency, frames of delay,
render-tick lateness, per-frame compute time, foot sliding per stance (with and without
pinning) and the L-theta error against exact."""
from __future__ import annotations

import math

import numpy as np

from gaitfit.model.contact import contact_point_slide_m
from gaitfit.runtime.pipeline import _HEEL, _TOE, Frame, Runtime


def _stats_ms(values, within_s: float | None = None) -> dict:
    x = np.asarray(values, dtype=float) * 1e3
    if x.size == 0:
        return {"n": 0}
    out = {"n": int(x.size), "p50_ms": float(np.percentile(x, 50)), "p99_ms": float(np.percentile(x, 99)),
           "max_ms": float(x.max()), "mean_ms": float(x.mean())}
    if within_s is not None:
        out["within_ms"], out["fraction_within"] = within_s * 1e3, float(np.mean(x <= within_s * 1e3))
    return out


class FootSlide:
    """Per stance (the model's contact, from its duty factor), in the belt frame: the range of the
    sole midpoint's x, raw pose and pinned pose, and the contact point's slide
    (gaitfit.model.contact.contact_point_slide_m) of the raw pose."""

    def __init__(self):
        self._open: dict = {}
        self.stances: list[dict] = []

    def add(self, f: Frame) -> None:
        for foot, down in zip("RL", f.contact):
            x_pinned = f.sole_x_m(foot) + f.distance_m
            x_raw = x_pinned - f.pin_offset_m
            if down:
                s = self._open.setdefault(foot, {"foot": foot, "t_start_s": f.t_s, "raw": [], "pinned": [],
                                                 "heel": [], "toe": [], "belt": []})
                s["raw"].append(x_raw)
                s["pinned"].append(x_pinned)
                unpin = np.array([f.pin_offset_m, 0.0])
                s["heel"].append(f.points_m[_HEEL[foot]] - unpin)
                s["toe"].append(f.points_m[_TOE[foot]] - unpin)
                s["belt"].append(f.distance_m)
            elif foot in self._open:
                s = self._open.pop(foot)
                self.stances.append({"foot": foot, "t_start_s": s["t_start_s"], "t_end_s": f.t_s,
                                     "slide_raw_m": float(np.ptp(s["raw"])), "slide_pinned_m": float(np.ptp(s["pinned"])),
                                     "slide_contact_m": contact_point_slide_m(s["heel"], s["toe"], s["belt"])})

    def summary(self) -> dict:
        raw = [s["slide_raw_m"] for s in self.stances]
        pinned = [s["slide_pinned_m"] for s in self.stances]
        contact = [s["slide_contact_m"] for s in self.stances]
        if not raw:
            return {"stances": 0}
        return {"stances": len(raw), "raw_mean_m": float(np.mean(raw)), "raw_max_m": float(np.max(raw)),
                "pinned_mean_m": float(np.mean(pinned)), "pinned_max_m": float(np.max(pinned)),
                "contact_mean_m": float(np.mean(contact)), "contact_max_m": float(np.max(contact))}


class RunMetrics:
    """Collects one runtime's numbers during a run."""

    def __init__(self, runtime: Runtime, *, clock: str):
        self.runtime, self.clock = runtime, clock
        self.key_latency_s: list[float] = []     # pulse arrival -> the runtime has taken it in
        self.frame_latency_s: list[float] = []   # pulse arrival -> the first frame drawn with it is done
        self.display_wait_s: list[float] = []    # that frame's time - the pulse's time (source clock)
        self.lateness_s: list[float] = []
        self.compute_s: list[float] = []
        self.lt_error_deg: list[float] = []
        self.slide = FootSlide()
        self.max_pin_m = 0.0
        self.frames = 0
        self._t: list[float] = []

    def add_pulse(self, arrival_s: float, taken_s: float) -> None:
        """A pulse arrived at arrival_s and the runtime had taken it in at taken_s (speed and
        distance updated; in lt mode a keyframe pulse's keyframe solved)."""
        self.key_latency_s.append(taken_s - arrival_s)

    def add_frame(self, f: Frame, *, pulse_arrivals_s=(), pulse_times_s=None, pose_done_s: float | None = None,
                  lateness_s: float | None = None) -> None:
        """A frame and the pulses it is the first to include: their arrival times (on the clock
        of pose_done_s) and their source times (default: the arrival times, one clock offline)."""
        self.frames += 1
        if len(self._t) < 3:
            self._t.append(f.t_s)
        self.compute_s.append(f.compute_s)
        done = f.t_s + f.compute_s if pose_done_s is None else pose_done_s
        self.frame_latency_s += [done - a for a in pulse_arrivals_s]
        self.display_wait_s += [f.t_s - t for t in (pulse_arrivals_s if pulse_times_s is None else pulse_times_s)]
        if lateness_s is not None:
            self.lateness_s.append(lateness_s)
        rt = self.runtime
        if rt.mode == "lt" and rt.clock.state is not None:
            exact = rt.model.angles_rad(rt.clock.state.phase, rt.clock.state.rate_mps)   # the speed pose, as drawn
            self.lt_error_deg.append(float(np.rad2deg(np.max(np.abs(f.angles_rad - exact)))))
        self.slide.add(f)
        self.max_pin_m = max(self.max_pin_m, abs(f.pin_offset_m))

    def _frame_period_s(self) -> float | None:
        return float(np.median(np.diff(self._t))) if len(self._t) > 1 else None

    def _frames_of_delay(self, period_s: float | None) -> dict:
        """Per pulse, the frames drawn after its arrival that did not include it (0: it is in
        the first frame after its arrival)."""
        if not self.display_wait_s or not period_s:
            return {"n": len(self.display_wait_s)}
        k = [math.floor(w / period_s + 1e-6) for w in self.display_wait_s]
        return {"n": len(k), "max": max(k), "counts": {str(v): k.count(v) for v in sorted(set(k))}}

    def summary(self) -> dict:
        """pulse_to_pose_latency is the headline figure: pulse_to_keyframe_latency in lt mode
        (the pulse's keyframe solved), pulse_to_frame_latency in exact mode (which evaluates
        the profile per frame, so a pulse is first posed in the next frame)."""
        lt = np.asarray(self.lt_error_deg)
        rt = self.runtime
        period = self._frame_period_s()
        key = _stats_ms(self.key_latency_s, period) if rt.mode == "lt" else None
        frame = _stats_ms(self.frame_latency_s, period)
        head = "pulse_to_keyframe_latency" if rt.mode == "lt" else "pulse_to_frame_latency"
        return {
            "runner": rt.model.name, "mode": rt.mode, "pin_feet": rt.pin_feet, "frames": self.frames,
            "clock": self.clock, "keyframes": rt.keyframes,
            "pulse_to_pose_latency": (key if rt.mode == "lt" else frame) | {"measures": head},
            "pulse_to_keyframe_latency": key,
            "pulse_to_frame_latency": frame,
            "display_wait": _stats_ms(self.display_wait_s, period),
            "frames_of_delay": self._frames_of_delay(period),
            "tick_lateness": _stats_ms(self.lateness_s),
            "pose_compute": _stats_ms(self.compute_s),
            "foot_sliding_per_stance": self.slide.summary(),
            "max_pin_offset_m": self.max_pin_m,
            "lt_error_vs_exact_deg": ({"rms": float(np.sqrt(np.mean(lt ** 2))), "max": float(lt.max())}
                                      if lt.size else None),
            "pulses": rt.est.pulses, "dropouts": rt.est.dropouts, "distance_m": rt.est.distance_m,
        }


def format_summary(s: dict) -> str:
    """A few lines for the terminal."""
    def ms(d):
        if not d.get("n"):
            return "-"
        within = f" ({100 * d['fraction_within']:.1f} % within one frame)" if "fraction_within" in d else ""
        return f"p50 {d['p50_ms']:.3f} / p99 {d['p99_ms']:.3f} / max {d['max_ms']:.3f} ms{within}"
    lines = [f"{s['runner']} ({s['mode']}, {s['frames']} frames, {s['keyframes']} keyframes, clock {s['clock']}):"]
    to_frame = f"{ms(s['pulse_to_frame_latency'])}  (arrival -> first frame with it drawn)"
    if s["pulse_to_keyframe_latency"]:
        lines += [f"  pulse-to-pose latency  {ms(s['pulse_to_keyframe_latency'])}  (arrival -> keyframe solved)",
                  f"  pulse-to-frame latency {to_frame}"]
    else:
        lines.append(f"  pulse-to-pose latency  {to_frame}")
    lines.append(f"  display wait           {ms(s['display_wait'])}  (frame time - pulse time)")
    d = s["frames_of_delay"]
    if d.get("counts"):
        lines.append(f"  frames of delay        max {d['max']}; {100 * d['counts'].get('0', 0) / d['n']:.1f} % of pulses "
                     f"in the first frame after their arrival")
    lines += [f"  render tick lateness   {ms(s['tick_lateness'])}",
              f"  pose computation       {ms(s['pose_compute'])}"]
    fs = s["foot_sliding_per_stance"]
    if fs.get("stances"):
        lines.append(f"  foot sliding per stance ({fs['stances']} stances): contact point mean "
                     f"{fs['contact_mean_m'] * 100:.1f} cm, max {fs['contact_max_m'] * 100:.1f} cm; sole midpoint raw "
                     f"mean {fs['raw_mean_m'] * 100:.1f} cm, max {fs['raw_max_m'] * 100:.1f} cm, pinned mean "
                     f"{fs['pinned_mean_m'] * 100:.2f} cm (pin shifts the body by up to {s['max_pin_offset_m'] * 100:.1f} cm)")
    if s["lt_error_vs_exact_deg"]:
        e = s["lt_error_vs_exact_deg"]
        lines.append(f"  L-theta angle error vs exact  rms {e['rms']:.3f} deg, max {e['max']:.3f} deg")
    return "\n".join(lines)
