"""Pulse log files (first version; the treadmill issue hardens this module).

    # gaitfit pulse log
    # format_version = 1
    # delta_s_m = 0.01
    # device = "simulator"
    # clock = "monotonic"
    # start_wall_time = "2026-12-13T12:00:00+00:00"
    seq,t_s
    0,0.000000000
    1,0.003333412
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.io.atomic import write_atomic
from gaitfit.pulses import PULSE_LOG_FORMAT_VERSION, PulseLog

MAGIC = "# gaitfit pulse log"


def format_header(delta_s_m: float, meta: dict) -> str:
    lines = [MAGIC, f"# format_version = {PULSE_LOG_FORMAT_VERSION}", f"# delta_s_m = {delta_s_m!r}"]
    for key, value in meta.items():
        if key not in ("format_version", "delta_s_m"):
            lines.append(f"# {key} = {json.dumps(value)}")
    return "\n".join(lines) + "\nseq,t_s\n"


def save_pulse_log(path, log: PulseLog) -> Path:
    rows = "".join(f"{s},{t:.9f}\n" for s, t in zip(log.seq.tolist(), log.t_s.tolist()))
    return write_atomic(path, format_header(log.delta_s_m, log.meta) + rows)


def load_pulse_log(path) -> PulseLog:
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    if not lines or lines[0].strip() != MAGIC:
        raise InputError(f"{where(path, 1)}: expected {MAGIC!r}, found {lines[0][:60]!r}")
    meta, i = {}, 1
    while i < len(lines) and lines[i].startswith("#"):
        key, sep, value = lines[i][1:].partition("=")
        if not sep:
            raise InputError(f"{where(path, i + 1)}: expected '# key = value', found {lines[i]!r}")
        meta[key.strip()] = json.loads(value.strip())
        i += 1
    if i >= len(lines) or lines[i].strip() != "seq,t_s":
        raise InputError(f"{where(path, i + 1)}: expected column header 'seq,t_s'")
    body = [ln for ln in lines[i + 1:] if ln.strip()]
    data = np.array([ln.split(",") for ln in body], dtype=float).reshape(-1, 2)
    return PulseLog(seq=data[:, 0].astype(np.int64), t_s=data[:, 1],
                    delta_s_m=float(meta.pop("delta_s_m")), meta=meta, source=str(path))
