"""Simulated runners with known truth: the virtual treadmill runner, a simulated cohort, and treadmill
feet that stay planted in stance (for validating events). Needs gaitfit.model only."""
