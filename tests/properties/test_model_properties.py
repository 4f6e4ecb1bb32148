"""Properties of the assembled models over the parameter space (issue 9, item 3).

For every physically valid vehicle and harvester (:mod:`parameter_space`), each of the
quarter, half and full models has symmetric M, C, K with M positive definite, C and K
positive semi-definite and definite respectively, and a state matrix whose eigenvalues all
lie in the open left half-plane (the coupled electromechanical system is passive and every
mode is damped through the tyre damping, shock, loss damper or coil).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from parameter_space import examples, official_ranges, parameter_sets, values_in_official_ranges
from regensus.errors import ParameterError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import ParameterSet

try:  # the assembly check of issue 9, item 1
    import regensus.model.conditioning  # noqa: F401
    HAS_CONDITIONING_CHECK = True
except ImportError:
    HAS_CONDITIONING_CHECK = False


def _symmetric(matrix: np.ndarray) -> bool:
    return np.allclose(matrix, matrix.T, rtol=0.0, atol=1e-12 * np.max(np.abs(matrix)))


@examples(2.5)
@given(parameter_sets())
def test_matrices_are_symmetric_and_mass_is_positive_definite(params):
    for name in MODEL_NAMES:
        model = build_model(name, params)
        M, C, K = model.mass_matrix, model.damping_matrix, model.stiffness_matrix
        for label, matrix in (("M", M), ("C", C), ("K", K)):
            assert _symmetric(matrix), (name, label)
        # Eigenvalues relative to the largest: M and K definite, C semi-definite.
        m = np.linalg.eigvalsh(M)
        assert m.min() > 1e-12 * m.max(), (name, m)
        k = np.linalg.eigvalsh(K)
        assert k.min() > 1e-12 * k.max(), (name, k)
        c = np.linalg.eigvalsh(C)
        assert c.min() > -1e-12 * c.max(), (name, c)
        np.linalg.cholesky(M)  # raises if M is not positive definite


@examples(2.5)
@given(parameter_sets())
def test_every_model_is_asymptotically_stable(params):
    for name in MODEL_NAMES:
        A = build_model(name, params).state_space.A
        assert np.all(np.isfinite(A)), name
        eigenvalues = np.linalg.eigvals(A)
        assert eigenvalues.size == build_model(name, params).n_states
        assert np.all(eigenvalues.real < 0), (name, eigenvalues[eigenvalues.real >= 0])


#: Smallest decay rate per unit |eigenvalue| (damping ratio, for an oscillatory mode)
#: accepted as stable: far above the rounding of the eigenvalues (~1e-16 relative), far below
#: any real vehicle (the least damped mode over the tests' ranges has about 7e-6).
MIN_DECAY_PER_EIGENVALUE = 1e-10


def check_refused_or_stable(data: dict) -> None:
    """Parameters in their valid ranges either are refused in one line or give stable models."""
    try:
        params = ParameterSet().updated(data)
        built = [build_model(name, params) for name in MODEL_NAMES]
        matrices = [model.state_space.A for model in built]
    except ParameterError as exc:  # a refused combination: one line naming the value
        message = str(exc)
        assert "\n" not in message and " = " in message and ": " in message, message
        return
    for model, A in zip(built, matrices):
        assert np.all(np.isfinite(A)), model.name
        for label, matrix in (("M", model.mass_matrix), ("C", model.damping_matrix),
                              ("K", model.stiffness_matrix)):
            assert _symmetric(matrix), (model.name, label)
        np.linalg.cholesky(model.mass_matrix)
        eigenvalues = np.linalg.eigvals(A)
        decay = -eigenvalues.real / np.abs(eigenvalues)
        assert np.all(decay > MIN_DECAY_PER_EIGENVALUE), (model.name, eigenvalues[np.argmin(decay)])


@pytest.mark.skipif(not official_ranges(), reason="the package has no table of valid ranges")
@examples(2.5)
@given(values_in_official_ranges(with_zero=HAS_CONDITIONING_CHECK))
def test_anything_in_the_valid_ranges_is_refused_in_one_line_or_gives_stable_models(data):
    """Across the whole documented valid range (not only near the paper's values).

    About half of the draws are refused (mostly an equivalent mass out of its derived
    range); the rest must be stable. Dampings are drawn exactly 0 too once assembly
    refuses undamped models (see the next test).
    """
    check_refused_or_stable(data)


#: Found by the test above when dampings may be 0 (before assembly refused undamped models,
#: issue 9 item 1): every value in its valid range, yet no mechanical damping at all (tyre,
#: shock, loss 0) and a generator so weak that its electrical damping is ~5e-17 N s/m: the
#: modes decay at rounding level, so "stable" cannot be told from "not". Kept as a regression.
UNDAMPED_IN_RANGE = {
    "vehicle": {"tyre_damping_n_s_per_m": 0.0, "shock_damping_n_s_per_m": 0.0},
    "harvester": {"loss_damping_n_s_per_m": 0.0, "generator_constant_v_s_per_rad": 1e-5,
                  "coil_resistance_ohm": 1e6, "load_resistance_ohm": 1e6,
                  "coil_inductance_h": 1e-3},
}


@pytest.mark.skipif(not HAS_CONDITIONING_CHECK, reason="the package does not check models at assembly")
def test_no_damping_anywhere_is_refused_or_stable():
    check_refused_or_stable(UNDAMPED_IN_RANGE)
