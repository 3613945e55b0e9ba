"""The transport interface in front of `bleak` (Bluetooth LE), and the real bleak implementation.

A *BLE bus* scans for devices advertising a service and connects to one; a *link* is one
connection: `characteristics()` (UUIDs it offers), `read(uuid)`, `subscribe(uuid)`, then
`next_notification(timeout_s)` -> (t_s, uuid, payload) or None on a timeout; it raises
ConnectionError once the connection dropped and EOFError when a replayed capture has ended;
`disconnect()`. UUIDs are the full 128-bit lower-case form (`full_uuid`).

`BleakBus` runs bleak's asyncio API on its own event loop in a background thread, so the
reader loop stays as synchronous as the HID one; notifications are stamped with the
reader's clock in bleak's callback. `bleak` is imported only when a BleakBus is made.
What a missing adapter, BlueZ/D-Bus or permission looks like is turned into one InputError
naming what is missing (`describe_ble_error`).
"""
from __future__ import annotations

import asyncio
import queue
import threading
import time
from dataclasses import asdict, dataclass
from typing import Protocol

from gaitfit.errors import InputError

BASE_UUID_SUFFIX = "-0000-1000-8000-00805f9b34fb"


def full_uuid(uuid: str) -> str:
    """'2acd', '0x2ACD' or the 128-bit form -> '00002acd-0000-1000-8000-00805f9b34fb'."""
    u = str(uuid).strip().lower()
    u = u[2:] if u.startswith("0x") else u
    if len(u) == 4 and all(c in "0123456789abcdef" for c in u):
        return f"0000{u}{BASE_UUID_SUFFIX}"
    if len(u) == 36 and u.count("-") == 4 and all(c in "0123456789abcdef-" for c in u):
        return u
    raise InputError(f"expected a Bluetooth UUID (4 hex digits or the 128-bit form), found {uuid!r}")


def short_uuid(uuid: str) -> str:
    u = full_uuid(uuid)
    return u[4:8] if u.endswith(BASE_UUID_SUFFIX) and u.startswith("0000") else u


@dataclass(frozen=True)
class BleDeviceInfo:
    """One advertising device, as a scan reports it."""

    address: str
    name: str = ""
    rssi: int | None = None
    service_uuids: tuple[str, ...] = ()

    def identity(self) -> dict:
        out = asdict(self)
        out["service_uuids"] = list(self.service_uuids)
        return out

    def label(self) -> str:
        return f"{self.address} {self.name or '(no name)'} RSSI {self.rssi if self.rssi is not None else '-'} dBm"


class BleLink(Protocol):
    def characteristics(self) -> set[str]: ...

    def read(self, uuid: str) -> bytes: ...

    def subscribe(self, uuid: str) -> None: ...

    def next_notification(self, timeout_s: float) -> tuple[float, str, bytes] | None: ...

    def disconnect(self) -> None: ...


class BleBus(Protocol):
    def scan(self, service_uuid: str, timeout_s: float) -> list[BleDeviceInfo]: ...

    def connect(self, info: BleDeviceInfo, timeout_s: float) -> BleLink: ...


def describe_ble_error(exc: BaseException) -> str:
    """What is missing, in one line, for the errors bleak raises when Bluetooth cannot be used."""
    name, text = type(exc).__name__, str(exc)
    reason = getattr(getattr(exc, "reason", None), "name", "")
    if isinstance(exc, PermissionError) or "AccessDenied" in text or "NotPermitted" in text or reason.startswith("DENIED"):
        return (f"no permission to use Bluetooth ({name}: {text}); on Linux add the user to the 'bluetooth' "
                f"group or allow it in the BlueZ D-Bus policy, on macOS allow Bluetooth for the terminal")
    if isinstance(exc, (FileNotFoundError, ConnectionRefusedError)) or "org.freedesktop.DBus" in text \
            or "ServiceUnknown" in text:
        return (f"no BlueZ Bluetooth service reachable over the D-Bus system bus ({name}: {text or 'socket missing'}); "
                f"install and start bluez (bluetoothd) or run where Bluetooth is available")
    if reason in ("NO_BLUETOOTH", "NO_BLE_CENTRAL_ROLE") or "adapter" in text.lower():
        return f"no Bluetooth adapter found ({name}: {text}); plug in or enable a Bluetooth LE adapter"
    if reason == "POWERED_OFF" or "powered off" in text.lower():
        return f"the Bluetooth adapter is powered off ({name}: {text}); switch Bluetooth on"
    return f"Bluetooth failed ({name}: {text})"


class _BleakLink:
    def __init__(self, bus: "BleakBus", client, clock):
        self.bus, self.client, self.clock = bus, client, clock
        self.queue: queue.Queue = queue.Queue()
        self.dropped = False

    def characteristics(self) -> set[str]:
        return {full_uuid(c.uuid) for s in self.client.services for c in s.characteristics}

    def read(self, uuid: str) -> bytes:
        return bytes(self.bus.call(self.client.read_gatt_char(full_uuid(uuid))))

    def subscribe(self, uuid: str) -> None:
        u = full_uuid(uuid)

        def on_notify(_char, data: bytearray) -> None:
            self.queue.put((self.clock(), u, bytes(data)))

        self.bus.call(self.client.start_notify(u, on_notify))

    def on_disconnect(self, _client) -> None:
        self.queue.put(None)

    def next_notification(self, timeout_s: float):
        if self.dropped:
            raise ConnectionError("the Bluetooth connection dropped")
        try:
            item = self.queue.get(timeout=max(0.0, timeout_s))
        except queue.Empty:
            return None
        if item is None:
            self.dropped = True
            raise ConnectionError("the Bluetooth connection dropped")
        return item

    def disconnect(self) -> None:
        try:
            self.bus.call(self.client.disconnect(), timeout_s=5.0)
        except Exception:                       # already gone: nothing to release
            pass


class BleakBus:
    """Real Bluetooth LE through bleak (BlueZ on Linux, CoreBluetooth, WinRT)."""

    def __init__(self, clock=time.perf_counter):
        try:
            import bleak
        except ImportError as exc:
            raise InputError(f"Bluetooth treadmills need the bleak package: {exc}") from None
        self._bleak, self.clock = bleak, clock
        self._loop = asyncio.new_event_loop()
        threading.Thread(target=self._loop.run_forever, name="gaitfit-bleak", daemon=True).start()

    def call(self, coro, timeout_s: float = 30.0):
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout_s)

    def _guard(self, coro, timeout_s: float):
        try:
            return self.call(coro, timeout_s)
        except TimeoutError:
            raise InputError(f"Bluetooth did not answer within {timeout_s:g} s (is bluetoothd hung?)") from None
        except (OSError, self._bleak.exc.BleakError) as exc:
            raise InputError(describe_ble_error(exc)) from None

    def scan(self, service_uuid: str, timeout_s: float) -> list[BleDeviceInfo]:
        found = self._guard(self._bleak.BleakScanner.discover(timeout=timeout_s, return_adv=True,
                                                               service_uuids=[full_uuid(service_uuid)]), timeout_s + 10)
        out = [BleDeviceInfo(d.address, d.name or adv.local_name or "", adv.rssi,
                             tuple(full_uuid(u) for u in adv.service_uuids)) for d, adv in found.values()]
        return sorted(out, key=lambda i: -(i.rssi if i.rssi is not None else -999))

    def connect(self, info: BleDeviceInfo, timeout_s: float) -> _BleakLink:
        link = _BleakLink(self, None, self.clock)
        client = self._bleak.BleakClient(info.address, disconnected_callback=link.on_disconnect, timeout=timeout_s)
        link.client = client
        try:
            self.call(client.connect(), timeout_s + 5)
        except self._bleak.exc.BleakDeviceNotFoundError:
            raise ConnectionError(f"{info.label()}: not found (out of range or switched off)") from None
        except (OSError, self._bleak.exc.BleakError, TimeoutError) as exc:
            raise ConnectionError(describe_ble_error(exc)) from None
        return link
