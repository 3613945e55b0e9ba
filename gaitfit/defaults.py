"""Defaults that command-line options show: one definition each, importable without JAX."""

SIM_DELTA_S_M = 0.01            # belt metres per pulse of the simulated treadmill
SIM_MARKER_RATE_HZ = 150.0      # marker sampling rate of the simulator (the shared dataset's rate)
SIM_PULSE_JITTER_S = 1e-4       # SD of pulse timestamp jitter
SIM_DURATION_S = 20.0
DEMO_OUT_DIR = "out/demo"
