"""Checks against a real USB HID treadmill; skipped when none matching configs/treadmills/*.toml is attached."""
from __future__ import annotations

import time

import pytest

from gaitfit.hardware.config import list_treadmill_configs
from gaitfit.hardware.decoder import CounterDecoder

pytestmark = pytest.mark.hardware


def attached():
    pytest.importorskip("hid")
    from gaitfit.hardware.transport import HidBus, find_device

    bus = HidBus()
    for config in list_treadmill_configs():
        info = find_device(bus, config)
        if info is not None:
            return bus, config, info
    pytest.skip("no USB HID treadmill matching configs/treadmills/*.toml is attached")


def test_attached_treadmill_sends_reports_its_layout_decodes():
    bus, config, info = attached()
    try:
        transport = bus.open(info)
    except OSError as exc:
        pytest.fail(f"{info.label()} is attached but cannot be opened ({exc}): see the udev rule in docs/treadmill.md")
    decoder, kinds = CounterDecoder(config.report), []
    deadline = time.monotonic() + 2.0
    try:
        while time.monotonic() < deadline:
            data = transport.read(max(64, config.report.length), 100)
            if data:
                kinds.append(decoder.feed(data, time.monotonic()).kind)
    finally:
        transport.close()
    assert "garbage" not in kinds, f"reports do not fit layout {config.name}: {kinds[:20]}"


def test_reader_process_connects_to_the_attached_treadmill():
    _, config, info = attached()
    from gaitfit.hardware.reader import ReaderProcess, ReaderSpec

    reader = ReaderProcess(ReaderSpec(config, serial_number=info.serial_number or None)).start()
    try:
        first = reader.get(30.0)
        assert first is not None and first[0] == "connected", first
        assert first[2]["vendor_id"] == config.vendor_id
    finally:
        reader.stop()
