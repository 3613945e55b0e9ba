"""What tests and evaluation code need of gaitfit.model beyond its modules' public names: one
import path for them, so no code outside the package names its private parts."""
from gaitfit.model.laws import _f64 as f64

__all__ = ["f64"]
