"""What tests and evaluation code need of gaitfit.viewer beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private modules."""
from gaitfit.viewer._stream import stream_log as stream_log

__all__ = [
    "stream_log",
]
