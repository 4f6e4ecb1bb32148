"""regensus: power harvested by regenerative shock absorbers on vehicle suspension models."""

__version__ = "0.1.0"
