"""Treadmill layouts: configs/treadmills/<name>.toml -> TreadmillConfig (defaults live here)."""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from gaitfit.defaults import config_dir
from gaitfit.errors import InputError
from gaitfit.hardware.ftms_config import load_ftms_config
from gaitfit.io.config_files import read_named_toml

CONFIG_DIR = config_dir() / "treadmills"


@dataclass(frozen=True)
class ReportLayout:
    """Where the pulse counter (and optionally a device timestamp) sits in an input report."""

    length: int
    counter_offset: int
    counter_bytes: int
    report_id: int = -1
    counter_endian: str = "little"
    counter_bits: int | None = None
    max_pulses_per_report: int = 64
    timestamp_offset: int | None = None
    timestamp_bytes: int = 2
    timestamp_endian: str = "little"
    timestamp_tick_s: float = 0.001

    def __post_init__(self):
        bits = 8 * self.counter_bytes if self.counter_bits is None else self.counter_bits
        object.__setattr__(self, "counter_bits", bits)
        _require(self.counter_bytes >= 1 and 1 <= bits <= 8 * self.counter_bytes,
                 f"counter_bytes >= 1 and 1 <= counter_bits <= 8 * counter_bytes, found {self.counter_bytes}, {bits}")
        _require(self.counter_offset >= 0 and self.counter_offset + self.counter_bytes <= self.length,
                 f"the counter (offset {self.counter_offset}, {self.counter_bytes} bytes) inside length {self.length}")
        _require(-1 <= self.report_id <= 255, f"report_id in -1..255, found {self.report_id}")
        _require(self.report_id < 0 or self.counter_offset >= 1, "counter_offset >= 1 when byte 0 is the report id")
        _require(1 <= self.max_pulses_per_report < 2 ** bits // 2,
                 f"1 <= max_pulses_per_report < 2**counter_bits / 2, found {self.max_pulses_per_report}")
        for key in ("counter_endian", "timestamp_endian"):
            _require(getattr(self, key) in ("little", "big"), f"{key} 'little' or 'big', found {getattr(self, key)!r}")
        if self.timestamp_offset is not None:
            _require(self.timestamp_offset >= 0 and self.timestamp_offset + self.timestamp_bytes <= self.length,
                     f"the timestamp (offset {self.timestamp_offset}, {self.timestamp_bytes} bytes) inside length {self.length}")
            _require(self.timestamp_tick_s > 0, f"timestamp_tick_s > 0, found {self.timestamp_tick_s}")

    @property
    def counter_modulus(self) -> int:
        return 2 ** self.counter_bits


@dataclass(frozen=True)
class TreadmillConfig:
    """One treadmill: how to find it on USB, how to read its reports, its belt travel per pulse."""

    name: str
    vendor_id: int
    product_id: int
    report: ReportLayout
    delta_s_m: float
    description: str = ""
    serial_number: str | None = None
    usage_page: int | None = None
    usage: int | None = None
    debounce_s: float = 0.0
    infer_dropouts: bool = False
    source: str = ""
    transport: str = "hid"

    def matches(self, info) -> bool:
        """Does a DeviceInfo (from enumeration) belong to this treadmill?"""
        return (info.vendor_id == self.vendor_id and info.product_id == self.product_id
                and self.serial_number in (None, info.serial_number)
                and self.usage_page in (None, info.usage_page) and self.usage in (None, info.usage))


def _require(ok: bool, expected: str) -> None:
    if not ok:
        raise InputError(f"treadmill report layout: expected {expected}")


def _table(doc: dict, key: str, path) -> dict:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise InputError(f"{path}: [{key}] must be a table, found {value!r}")
    return value


def _known(table: dict, allowed, section: str, path) -> dict:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise InputError(f"{path}: unknown key(s) {unknown} in [{section}]; expected some of {sorted(allowed)}")
    return table


def config_path(name_or_path: str) -> Path:
    """A name means configs/treadmills/<name>.toml; anything with a suffix or a slash is a path."""
    p = Path(name_or_path)
    if p.suffix or len(p.parts) > 1:
        return p
    return CONFIG_DIR / f"{name_or_path}.toml"


def load_treadmill_config(name_or_path: str) -> TreadmillConfig:
    path, doc = read_named_toml("treadmills", name_or_path, what="treadmill config")
    if doc.get("transport", "hid") != "hid":
        return _other_transport(path, doc)
    _known(doc, ("name", "description", "transport", "match", "report", "belt", "timing"), "top level", path)
    match = _known(_table(doc, "match", path), ("vendor_id", "product_id", "serial_number", "usage_page", "usage"), "match", path)
    report = _known(_table(doc, "report", path), [f.name for f in fields(ReportLayout)], "report", path)
    belt = _known(_table(doc, "belt", path), ("delta_s_m",), "belt", path)
    timing = _known(_table(doc, "timing", path), ("debounce_s", "infer_dropouts"), "timing", path)
    try:
        layout = ReportLayout(**report)
        config = TreadmillConfig(name=str(doc.get("name", path.stem)), description=str(doc.get("description", "")),
                                 vendor_id=int(match["vendor_id"]), product_id=int(match["product_id"]),
                                 serial_number=match.get("serial_number"), usage_page=match.get("usage_page"),
                                 usage=match.get("usage"), report=layout, delta_s_m=float(belt["delta_s_m"]),
                                 debounce_s=float(timing.get("debounce_s", 0.0)),
                                 infer_dropouts=bool(timing.get("infer_dropouts", False)), source=str(path))
    except KeyError as exc:
        raise InputError(f"{path}: missing required key {exc.args[0]!r}") from None
    except (TypeError, InputError) as exc:
        raise InputError(f"{path}: {exc}") from None
    if not config.delta_s_m > 0:
        raise InputError(f"{path}: [belt] delta_s_m must be > 0 m per pulse, found {config.delta_s_m}")
    return config


def _other_transport(path, doc: dict):
    """A Bluetooth FTMS treadmill (`transport = "ftms"`); anything else is refused by name."""
    if doc["transport"] != "ftms":
        raise InputError(f"{path}: transport must be 'hid' (the default) or 'ftms', found {doc['transport']!r}")
    return load_ftms_config(path, doc)


def list_treadmill_configs() -> list[TreadmillConfig]:
    return [load_treadmill_config(str(p)) for p in sorted(CONFIG_DIR.glob("*.toml"))]
