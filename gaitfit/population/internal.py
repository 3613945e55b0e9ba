"""What tests and evaluation code need of gaitfit.population beyond its public face (its __init__.py):
one import path for them, so no code outside the package names its private modules."""
from gaitfit.population._design import affine_design as affine_design
from gaitfit.population._design import stack_blocks as stack_blocks
from gaitfit.population._lawfit import law_residuals as law_residuals

__all__ = [
    "affine_design",
    "stack_blocks",
    "law_residuals",
]
