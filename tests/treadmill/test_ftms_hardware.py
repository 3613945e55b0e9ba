"""Checks against a real Bluetooth FTMS treadmill; skipped when Bluetooth cannot be used or none advertises."""
from __future__ import annotations

import time

import pytest

from gaitfit.errors import InputError
from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.ftms_decode import FTMS_SERVICE_UUID, TREADMILL_DATA_UUID, TreadmillDataAssembler

pytestmark = pytest.mark.hardware


def advertising():
    pytest.importorskip("bleak")
    from gaitfit.hardware.ble import BleakBus

    try:
        bus = BleakBus()
        found = bus.scan(FTMS_SERVICE_UUID, 5.0)
    except InputError as exc:
        pytest.skip(f"Bluetooth not usable here: {exc}")
    if not found:
        pytest.skip("no FTMS treadmill advertising service 0x1826")
    return bus, found[0]


def test_an_advertising_treadmill_sends_treadmill_data_that_decodes():
    bus, info = advertising()
    config = load_treadmill_config("ftms")
    link = bus.connect(info, config.connect_timeout_s)
    try:
        if TREADMILL_DATA_UUID not in link.characteristics():
            pytest.skip(f"{info.label()} advertises FTMS but is not a treadmill")
        link.subscribe(TREADMILL_DATA_UUID)
        asm, records, deadline = TreadmillDataAssembler(), [], time.monotonic() + 5.0
        while time.monotonic() < deadline:
            item = link.next_notification(0.5)
            if item is not None and item[1] == TREADMILL_DATA_UUID:
                rec = asm.feed(item[2])              # a malformed packet fails the test with its name
                if rec is not None:
                    records.append((item[0], rec))
    finally:
        link.disconnect()
    assert len(records) >= 2, f"{info.label()}: {len(records)} Treadmill Data record(s) in 5 s"
    assert all(r.speed_mps is not None and 0 <= r.speed_mps < 12 for _, r in records)
