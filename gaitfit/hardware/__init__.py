"""Treadmill hardware: USB HID transport (hidapi, imported lazily), a fake replay bus,
the report decoder, treadmill layouts from configs/treadmills/*.toml, the reader process;
Bluetooth FTMS treadmills (bleak, imported lazily): the Treadmill Data decoder, pulses
placed from speed and distance, captures and their replay, the FTMS reader."""
from gaitfit.hardware.config import ReportLayout as ReportLayout
from gaitfit.hardware.config import TreadmillConfig as TreadmillConfig
from gaitfit.hardware.config import load_treadmill_config as load_treadmill_config
from gaitfit.hardware.decoder import CounterDecoder as CounterDecoder
from gaitfit.hardware.transport import DeviceInfo as DeviceInfo
from gaitfit.hardware.ble import BleDeviceInfo as BleDeviceInfo
from gaitfit.hardware.ftms_config import FtmsConfig as FtmsConfig
from gaitfit.hardware.ftms_decode import TreadmillData as TreadmillData
from gaitfit.hardware.ftms_decode import TreadmillDataAssembler as TreadmillDataAssembler
from gaitfit.hardware.ftms_decode import decode_treadmill_data as decode_treadmill_data
from gaitfit.hardware.ftms_pulses import PulsePlacer as PulsePlacer
