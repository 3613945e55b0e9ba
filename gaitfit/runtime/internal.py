"""What tests and evaluation code need of gaitfit.runtime beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private parts."""
from gaitfit.runtime.pipeline import _HEEL as HEEL
from gaitfit.runtime.pipeline import _TOE as TOE
from gaitfit.runtime.pipeline import _Key as Key
from gaitfit.runtime.pipeline import _lerp_key as lerp_key

__all__ = ["HEEL", "TOE", "Key", "lerp_key"]
