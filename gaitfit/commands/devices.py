"""`gaitfit devices`: list USB HID devices and Bluetooth FTMS treadmills; mark the treadmills a config matches."""
from __future__ import annotations

import json
import sys

HELP = ("list USB HID devices (vendor/product id, serial, interface, usage) and Bluetooth FTMS treadmills "
        "advertising (name, address, RSSI, speed range); mark configured treadmills")


def add_arguments(parser) -> None:
    from gaitfit.checks import number_in
    parser.add_argument("--json", action="store_true", help="print the list as JSON")
    parser.add_argument("--ble-timeout", type=number_in(0, 120, lo_open=True, unit="s"), default=5.0,
                        help="seconds to scan for Bluetooth FTMS treadmills (default 5)")
    parser.add_argument("--no-bluetooth", action="store_true", help="list USB HID devices only")


def describe(devices, configs) -> list[dict]:
    """One dict per device: its identity and the names of the treadmill configs that match it."""
    return [{**d.identity(), "treadmills": [c.name for c in configs if c.matches(d)]} for d in devices]


def _bluetooth(args, configs) -> list[dict]:
    """FTMS treadmills seen advertising; a Bluetooth that cannot be used is a note, not a failure."""
    from gaitfit.errors import InputError
    from gaitfit.hardware.ble import BleakBus
    from gaitfit.hardware.ftms_reader import list_ftms_treadmills

    try:
        return list_ftms_treadmills(BleakBus(), configs, scan_timeout_s=args.ble_timeout)
    except InputError as exc:
        print(f"gaitfit devices: Bluetooth not scanned: {exc}", file=sys.stderr)
        return []


def _ftms_line(r: dict) -> str:
    sr = r["speed_range"]
    speed = (f"speed {sr['min_kmh']:.2f}-{sr['max_kmh']:.2f} km/h step {sr['increment_kmh']:.2f}"
             if isinstance(sr, dict) else "speed range -")
    mark = f"  <- treadmill {', '.join(r['treadmills'])}" if r["treadmills"] else ""
    return f"ftms {r['address']}  {r['name'] or '(no name)'}  RSSI {r['rssi']} dBm  {speed}{mark}"


def run(args) -> int:
    from gaitfit.hardware.config import list_treadmill_configs
    from gaitfit.hardware.transport import HidBus

    configs = list_treadmill_configs()
    rows = describe(HidBus().enumerate(), configs)
    ftms = [] if args.no_bluetooth else _bluetooth(args, configs)
    if args.json:
        print(json.dumps(rows + ftms, indent=2))
        return 0
    if not rows:
        print("no HID devices found")
    for r in rows:
        mark = f"  <- treadmill {', '.join(r['treadmills'])}" if r["treadmills"] else ""
        print(f"{r['vendor_id']:04x}:{r['product_id']:04x}  serial {r['serial_number'] or '-':<12} "
              f"interface {r['interface_number']:>2}  usage {r['usage_page']:04x}:{r['usage']:04x}  "
              f"{r['manufacturer']} {r['product']}{mark}")
    for r in ftms:
        print(_ftms_line(r))
    return 0
