"""Exact first-order-hold simulation of linear time-invariant systems."""

from regensus.solvers.lti.core import *  # noqa: F401,F403
