"""Solvers: harmonic response, expected values from the road PSD, and time-domain simulation."""
