"""The bleak transport's plumbing against stand-ins of bleak's client (no adapter here): its event
loop thread, notifications stamped and queued, a dropped link, bleak's errors mapped."""
from __future__ import annotations

import asyncio

import pytest

bleak = pytest.importorskip("bleak")

from gaitfit.errors import InputError  # noqa: E402
from gaitfit.hardware.ble import BleakBus, BleDeviceInfo, full_uuid, short_uuid  # noqa: E402

TD = "00002acd-0000-1000-8000-00805f9b34fb"


class _Char:
    def __init__(self, uuid):
        self.uuid = uuid


class _Service:
    def __init__(self, uuids):
        self.characteristics = [_Char(u) for u in uuids]


class FakeClient:
    """What gaitfit uses of bleak.BleakClient: connect, services, read_gatt_char, start_notify, disconnect."""

    fail_with = None
    last = None

    def __init__(self, address, disconnected_callback=None, timeout=10.0):
        self.address, self.on_disconnect, self.callbacks = address, disconnected_callback, {}
        self.services = [_Service([TD, "00002ad4-0000-1000-8000-00805f9b34fb"])]
        FakeClient.last = self

    async def connect(self):
        if FakeClient.fail_with is not None:
            raise FakeClient.fail_with

    async def read_gatt_char(self, uuid):
        return bytearray.fromhex("6400d0070a00")

    async def start_notify(self, uuid, callback):
        self.callbacks[uuid] = callback

    async def disconnect(self):
        return True

    def notify(self, loop, uuid, data):
        loop.call_soon_threadsafe(self.callbacks[uuid], _Char(uuid), bytearray(data))

    def drop(self, loop):
        loop.call_soon_threadsafe(self.on_disconnect, self)


def test_notifications_are_stamped_queued_and_a_drop_raises(monkeypatch):
    monkeypatch.setattr(bleak, "BleakClient", FakeClient)
    FakeClient.fail_with = None
    ticks = iter(range(100, 200))
    bus = BleakBus(clock=lambda: float(next(ticks)))
    link = bus.connect(BleDeviceInfo("AA:BB:CC:DD:EE:FF", "T"), 5.0)
    assert TD in link.characteristics() and link.read("2ad4") == bytes.fromhex("6400d0070a00")
    link.subscribe("2acd")
    assert link.next_notification(0.05) is None
    FakeClient.last.notify(bus._loop, TD, b"\x00\x00\x38\x04")
    t, uuid, payload = link.next_notification(2.0)
    assert (uuid, payload) == (TD, b"\x00\x00\x38\x04") and t >= 100.0
    FakeClient.last.drop(bus._loop)
    with pytest.raises(ConnectionError):
        link.next_notification(2.0)
    with pytest.raises(ConnectionError):
        link.next_notification(0.0)                   # stays dropped
    link.disconnect()


def test_connect_errors_become_connection_errors_that_say_why(monkeypatch):
    monkeypatch.setattr(bleak, "BleakClient", FakeClient)
    bus = BleakBus()
    info = BleDeviceInfo("AA:BB:CC:DD:EE:FF", "T", -70)
    FakeClient.fail_with = bleak.exc.BleakDeviceNotFoundError("AA:BB:CC:DD:EE:FF")
    with pytest.raises(ConnectionError, match="not found"):
        bus.connect(info, 1.0)
    FakeClient.fail_with = bleak.exc.BleakDBusError("org.freedesktop.DBus.Error.AccessDenied", ["denied"])
    with pytest.raises(ConnectionError, match="no permission to use Bluetooth"):
        bus.connect(info, 1.0)
    FakeClient.fail_with = None


def test_a_scan_that_bleak_cannot_run_is_one_named_input_error(monkeypatch):
    async def discover(**kw):
        raise bleak.exc.BleakBluetoothNotAvailableError("No Bluetooth adapters found.",
                                                        bleak.exc.BleakBluetoothNotAvailableReason.NO_BLUETOOTH)

    monkeypatch.setattr(bleak.BleakScanner, "discover", staticmethod(discover))
    with pytest.raises(InputError, match="^no Bluetooth adapter found"):
        BleakBus().scan("1826", 0.1)

    async def hang(**kw):
        await asyncio.sleep(10)

    monkeypatch.setattr(bleak.BleakScanner, "discover", staticmethod(hang))
    bus = BleakBus()

    def late(coro, timeout_s):                        # what run_coroutine_threadsafe(...).result(timeout) raises
        coro.close()
        raise TimeoutError

    monkeypatch.setattr(bus, "call", late)
    with pytest.raises(InputError, match="did not answer"):
        bus.scan("1826", 0.1)


def test_uuids():
    assert full_uuid("0x2ACD") == TD == full_uuid(TD.upper()) and short_uuid(TD) == "2acd"
    with pytest.raises(InputError, match="expected a Bluetooth UUID"):
        full_uuid("2acdx")
