"""Suite-wide settings. Under CI (``CI=true``) Hypothesis runs derandomized, so a red build is reproducible."""
import os

from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev"))

# Plots are written to files only; never open a window.
os.environ.setdefault("MPLBACKEND", "Agg")
