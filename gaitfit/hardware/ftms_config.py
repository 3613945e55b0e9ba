"""The `ftms` treadmill kind: configs/treadmills/<name>.toml with `transport = "ftms"` -> FtmsConfig.

Defaults live here (and in gaitfit.hardware.ftms_pulses for the odometer rules).
"""
from __future__ import annotations

from dataclasses import dataclass

from gaitfit.errors import InputError
from gaitfit.hardware.ftms_pulses import DISTANCE_JUMP_M, DISTANCE_TOLERANCE_M

SCAN_TIMEOUT_S = 10.0
CONNECT_TIMEOUT_S = 20.0
DISPLAY_DELAY_S = 1.2          # > one notification period (1 s) plus Bluetooth jitter


@dataclass(frozen=True)
class FtmsConfig:
    """A Bluetooth FTMS treadmill: how to find it, the belt travel per synthesised pulse, the rules."""

    name: str
    delta_s_m: float
    description: str = ""
    address: str | None = None
    name_prefix: str = ""
    scan_timeout_s: float = SCAN_TIMEOUT_S
    connect_timeout_s: float = CONNECT_TIMEOUT_S
    distance_tolerance_m: float = DISTANCE_TOLERANCE_M
    distance_jump_m: float = DISTANCE_JUMP_M
    display_delay_s: float = DISPLAY_DELAY_S
    debounce_s: float = 0.0
    infer_dropouts: bool = False
    source: str = ""
    transport: str = "ftms"

    def matches(self, info) -> bool:
        """HID enumeration never shows an FTMS treadmill."""
        return False

    def matches_ble(self, info) -> bool:
        return (self.address is None or info.address.lower() == self.address.lower()) \
            and info.name.startswith(self.name_prefix)


def is_ftms(config) -> bool:
    return getattr(config, "transport", "hid") == "ftms"


def _section(doc: dict, key: str, allowed, path) -> dict:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise InputError(f"{path}: [{key}] must be a table, found {value!r}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise InputError(f"{path}: unknown key(s) {unknown} in [{key}]; expected some of {sorted(allowed)}")
    return value


def load_ftms_config(path, doc: dict) -> FtmsConfig:
    unknown = sorted(set(doc) - {"name", "description", "transport", "match", "belt", "ftms"})
    if unknown:
        raise InputError(f"{path}: unknown key(s) {unknown} at the top level of an ftms treadmill")
    match = _section(doc, "match", ("address", "name_prefix"), path)
    belt = _section(doc, "belt", ("delta_s_m",), path)
    ftms = _section(doc, "ftms", ("scan_timeout_s", "connect_timeout_s", "distance_tolerance_m", "distance_jump_m",
                                  "display_delay_s"), path)
    try:
        config = FtmsConfig(name=str(doc.get("name", path.stem)), description=str(doc.get("description", "")),
                            delta_s_m=float(belt["delta_s_m"]), address=match.get("address"),
                            name_prefix=str(match.get("name_prefix", "")),
                            **{k: float(v) for k, v in ftms.items()}, source=str(path))
    except KeyError as exc:
        raise InputError(f"{path}: missing required key {exc.args[0]!r}") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{path}: {exc}") from None
    for key in ("delta_s_m", "scan_timeout_s", "connect_timeout_s", "distance_tolerance_m", "distance_jump_m"):
        if not getattr(config, key) > 0:
            raise InputError(f"{path}: {key} must be > 0, found {getattr(config, key)}")
    if not config.display_delay_s >= 0:
        raise InputError(f"{path}: display_delay_s must be >= 0 s, found {config.display_delay_s}")
    return config
