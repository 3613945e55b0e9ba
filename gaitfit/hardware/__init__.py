"""Treadmill hardware: USB HID transport (hidapi, imported lazily), a fake replay bus,
the report decoder, treadmill layouts from configs/treadmills/*.toml, the reader process."""
from gaitfit.hardware.config import ReportLayout as ReportLayout
from gaitfit.hardware.config import TreadmillConfig as TreadmillConfig
from gaitfit.hardware.config import load_treadmill_config as load_treadmill_config
from gaitfit.hardware.decoder import CounterDecoder as CounterDecoder
from gaitfit.hardware.transport import DeviceInfo as DeviceInfo
