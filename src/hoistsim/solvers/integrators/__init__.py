"""Time integrators: they know nothing of ropes, only of ``M q̈ + C q̇ + K q = F``."""
