"""The one place gaitfit configures JAX: float64 everywhere (the model is checked to 1e-9)."""
import jax

jax.config.update("jax_enable_x64", True)
