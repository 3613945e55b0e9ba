"""Treadmill layouts from configs/treadmills/*.toml."""
from __future__ import annotations

import pytest

from gaitfit.errors import InputError
from gaitfit.hardware.config import config_path, list_treadmill_configs, load_treadmill_config
from gaitfit.hardware.transport import DeviceInfo

GOOD = """
name = "t1"
[match]
vendor_id = 0x1234
product_id = 0x0001
[report]
length = 4
counter_offset = 1
counter_bytes = 2
report_id = 2
[belt]
delta_s_m = 0.02
"""


def test_generic_layout_is_the_documented_one():
    c = load_treadmill_config("generic")
    assert (c.vendor_id, c.product_id, c.serial_number) == (0x16C0, 0x05DF, None)
    r = c.report
    assert (r.report_id, r.length, r.counter_offset, r.counter_bytes, r.counter_endian, r.counter_bits) == \
        (1, 8, 1, 4, "little", 32)
    assert r.timestamp_offset is None and c.delta_s_m == 0.01
    assert c.debounce_s == 0.0 and c.infer_dropouts is False
    assert "generic" in [x.name for x in list_treadmill_configs()]


def test_a_minimal_layout_gets_the_defaults(tmp_path):
    (tmp_path / "t1.toml").write_text(GOOD)
    c = load_treadmill_config(str(tmp_path / "t1.toml"))
    assert c.name == "t1" and c.report.counter_bits == 16 and c.report.max_pulses_per_report == 64
    assert c.matches(DeviceInfo(0x1234, 1, serial_number="any")) and not c.matches(DeviceInfo(0x1234, 2))


def test_match_narrows_by_serial_and_usage(tmp_path):
    (tmp_path / "t2.toml").write_text(GOOD.replace("product_id = 0x0001", 'product_id = 1\nserial_number = "S1"\nusage_page = 0xff00'))
    c = load_treadmill_config(str(tmp_path / "t2.toml"))
    assert c.matches(DeviceInfo(0x1234, 1, serial_number="S1", usage_page=0xFF00))
    assert not c.matches(DeviceInfo(0x1234, 1, serial_number="S2", usage_page=0xFF00))
    assert not c.matches(DeviceInfo(0x1234, 1, serial_number="S1", usage_page=1))


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("delta_s_m = 0.02", "delta_s_m = 0"), "delta_s_m must be > 0"),
    (lambda t: t.replace("counter_bytes = 2", "counter_bytes = 4"), "inside length 4"),
    (lambda t: t.replace("vendor_id = 0x1234\n", ""), "missing required key 'vendor_id'"),
    (lambda t: t + "\n[timing]\ndebounce = 1\n", r"unknown key\(s\) \['debounce'\] in \[timing\]"),
    (lambda t: t + "\n[extra]\n", r"unknown key\(s\) \['extra'\] in \[top level\]"),
    (lambda t: t.replace("[belt]", "[belt"), "not valid TOML"),
    (lambda t: t.replace("length = 4", "length = 'four'"), "t3.toml"),
])
def test_bad_layouts_are_rejected_with_the_file_named(tmp_path, edit, message):
    path = tmp_path / "t3.toml"
    path.write_text(edit(GOOD))
    with pytest.raises(InputError, match=message):
        load_treadmill_config(str(path))


def test_names_and_paths():
    assert config_path("generic").name == "generic.toml" and config_path("generic").parent.name == "treadmills"
    assert str(config_path("my/own.toml")) == "my/own.toml"
    with pytest.raises(InputError, match="treadmill config 'nosuch' not found; known: .*generic"):
        load_treadmill_config("nosuch")
