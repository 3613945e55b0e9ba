"""The transport interface in front of `hid.device`, and the real hidapi implementation.

A *bus* enumerates devices and opens one; a *transport* reads input reports:
`read(max_len, timeout_ms)` returns the report bytes, b"" on timeout, raises OSError
when the device is gone (unplugged) and EOFError when a replayed recording has ended.
`hid` (hidapi) is imported only when a HidBus is used.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Protocol


@dataclass(frozen=True)
class DeviceInfo:
    """One HID interface, as enumeration reports it."""

    vendor_id: int
    product_id: int
    serial_number: str = ""
    manufacturer: str = ""
    product: str = ""
    interface_number: int = -1
    usage_page: int = 0
    usage: int = 0
    release_number: int = 0
    path: bytes = b""

    @classmethod
    def from_hid(cls, d: dict) -> "DeviceInfo":
        """From one dict of hid.enumerate()."""
        return cls(vendor_id=int(d.get("vendor_id") or 0), product_id=int(d.get("product_id") or 0),
                   serial_number=d.get("serial_number") or "", manufacturer=d.get("manufacturer_string") or "",
                   product=d.get("product_string") or "", interface_number=int(d.get("interface_number", -1)),
                   usage_page=int(d.get("usage_page") or 0), usage=int(d.get("usage") or 0),
                   release_number=int(d.get("release_number") or 0), path=bytes(d.get("path") or b""))

    def identity(self) -> dict:
        """JSON-ready identity (for the pulse log header and `gaitfit devices --json`)."""
        out = asdict(self)
        out["path"] = self.path.decode("utf-8", "replace")
        return out

    def label(self) -> str:
        return (f"{self.vendor_id:04x}:{self.product_id:04x} serial {self.serial_number or '-'} "
                f"interface {self.interface_number} usage {self.usage_page:04x}:{self.usage:04x} "
                f"{self.manufacturer} {self.product}".rstrip())


class Transport(Protocol):
    def read(self, max_len: int, timeout_ms: int) -> bytes: ...

    def close(self) -> None: ...


class Bus(Protocol):
    def enumerate(self) -> list[DeviceInfo]: ...

    def open(self, info: DeviceInfo) -> Transport: ...


class HidTransport:
    """An open hidapi device."""

    def __init__(self, device, info: DeviceInfo):
        self._dev, self.info = device, info

    def read(self, max_len: int, timeout_ms: int) -> bytes:
        data = self._dev.read(max_len, timeout_ms)   # raises OSError ("read error") once unplugged
        return bytes(data)

    def close(self) -> None:
        try:
            self._dev.close()
        except OSError:
            pass


class HidBus:
    """Real USB HID devices through the `hidapi` package (module `hid`)."""

    def __init__(self):
        try:
            import hid
        except ImportError as exc:
            from gaitfit.errors import InputError

            raise InputError(f"USB HID needs the hidapi package (module 'hid'): {exc}") from None
        self._hid = hid

    def enumerate(self) -> list[DeviceInfo]:
        return [DeviceInfo.from_hid(d) for d in self._hid.enumerate()]

    def open(self, info: DeviceInfo) -> HidTransport:
        dev = self._hid.device()
        if info.path:
            dev.open_path(info.path)
        else:
            dev.open(info.vendor_id, info.product_id, info.serial_number or None)
        dev.set_nonblocking(False)
        return HidTransport(dev, info)


def find_device(bus: Bus, config, serial_number: str | None = None) -> DeviceInfo | None:
    """The first enumerated device that the treadmill config (and the serial, if given) matches."""
    for info in bus.enumerate():
        if config.matches(info) and serial_number in (None, info.serial_number):
            return info
    return None
