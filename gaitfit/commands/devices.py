"""`gaitfit devices`: list USB HID devices and mark the treadmills a config matches."""
from __future__ import annotations

import json

HELP = "list USB HID devices (vendor/product id, serial, interface, usage); mark configured treadmills"


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print the list as JSON")


def describe(devices, configs) -> list[dict]:
    """One dict per device: its identity and the names of the treadmill configs that match it."""
    return [{**d.identity(), "treadmills": [c.name for c in configs if c.matches(d)]} for d in devices]


def run(args) -> int:
    from gaitfit.hardware.config import list_treadmill_configs
    from gaitfit.hardware.transport import HidBus

    rows = describe(HidBus().enumerate(), list_treadmill_configs())
    if args.json:
        print(json.dumps(rows, indent=2))
    elif not rows:
        print("no HID devices found")
    else:
        for r in rows:
            mark = f"  <- treadmill {', '.join(r['treadmills'])}" if r["treadmills"] else ""
            print(f"{r['vendor_id']:04x}:{r['product_id']:04x}  serial {r['serial_number'] or '-':<12} "
                  f"interface {r['interface_number']:>2}  usage {r['usage_page']:04x}:{r['usage']:04x}  "
                  f"{r['manufacturer']} {r['product']}{mark}")
    return 0
