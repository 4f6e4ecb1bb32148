"""Exact first-order-hold simulation of linear time-invariant systems.

The continuous system ``x' = A x + B u``, ``y = C x + D u`` is driven by an input sampled on
a uniform grid ``t_k = k h`` and interpolated linearly between samples (first-order hold).
With that input the step map is exact, so a stiff pole (an electrical pole at -2e5 1/s next
to mechanical modes of a few hertz) costs no sub-steps, and the integrals of quadratic forms
of ``w = [x; u; d]`` (energies, mean powers) are exact too. The package knows nothing about
vehicles.

Modules, in the order a run uses them:

* :mod:`~regensus.solvers.lti.validate`: input checks of matrices, forms and indices;
* :mod:`~regensus.solvers.lti.discretize`: the exact step map, Van Loan integrals, modal basis;
* :mod:`~regensus.solvers.lti.propagate`: the modal and blocked propagators over a chunk;
* :mod:`~regensus.solvers.lti.stream`: arrays, streams and callables as validated chunks;
* :mod:`~regensus.solvers.lti.moments`: exact quadratic integrals over a run and windows;
* :mod:`~regensus.solvers.lti.simulate`: :class:`LTISimulator`, :class:`LTIResult`;
* :mod:`~regensus.solvers.lti.reduce`: the reachable subspace of a system.
"""

from regensus.solvers.lti.discretize import DEFAULT_CONDITION_LIMIT, METHODS, DiscreteFOH, ModalBasis
from regensus.solvers.lti.moments import IntervalIntegrals, output_quadratic_form
from regensus.solvers.lti.reduce import reachable_basis
from regensus.solvers.lti.simulate import LTIResult, LTISimulator, OutputObserver, simulate_lti
from regensus.solvers.lti.stream import DEFAULT_CHUNK_SIZE

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "DEFAULT_CONDITION_LIMIT",
    "METHODS",
    "ModalBasis",
    "DiscreteFOH",
    "IntervalIntegrals",
    "LTIResult",
    "LTISimulator",
    "OutputObserver",
    "simulate_lti",
    "output_quadratic_form",
    "reachable_basis",
]
