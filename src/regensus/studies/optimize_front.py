"""Two objectives at once: a front of designs by pymoo's NSGA-II (for :mod:`regensus.studies.optimize`).

The first population is a seeded Latin hypercube over the bounds with the baseline as its
first member (when it lies inside them); each generation is evaluated at once through the
executor (:meth:`~regensus.studies.optimize` records). Constraints are NSGA-II's inequality
constraints, each a relative excess (<= 0 when met); a design whose parameters are invalid
is worse than any in both objectives and every constraint.

The front returned is that of every feasible design evaluated (not only the last
population's), by :func:`~regensus.studies.pareto.pareto_front`; its ``best`` is the front's
design best in the first objective (the second breaking a tie). With no feasible design,
``best`` is the design of least summed violation and the front is empty.
"""

from __future__ import annotations

import numpy as np

from regensus.studies.pareto import pareto_front
from regensus.studies.scenario import FIGURE_NAMES

__all__ = ["nsga2_front"]

# The objectives' and constraints' value for a design whose parameters are invalid.
_INVALID = 1e16


def _excess(constraint, figures: dict, baseline: dict) -> float:
    """The constraint's relative excess: <= 0 when met (pymoo's rule)."""
    limit = constraint.limit(baseline)
    value = figures[constraint.name]
    excess = value - limit if constraint.op == "<=" else limit - value
    return excess / (abs(limit) if limit != 0 else 1.0)


def _problem(objectives, constraints, records, bounds, baseline):
    from pymoo.core.problem import Problem

    columns = [FIGURE_NAMES.index(o.name) for o in objectives]

    class DesignProblem(Problem):
        """The designs' objectives (to minimize) and constraints, a population at a time."""

        def _evaluate(self, X, out, *args, **kwargs):
            first = records.count
            records.evaluate(list(np.asarray(X, dtype=float)))
            F, G = [], []
            for k in range(first, records.count):
                row = records.rows[k]
                if row[-1] != 1.0 or np.isnan(row[columns]).any():
                    F.append([_INVALID] * len(objectives))
                    G.append([_INVALID] * len(constraints))
                    continue
                figures = records.figures(k)
                F.append([o.energy(float(row[c])) for o, c in zip(objectives, columns)])
                G.append([_excess(c, figures, baseline) for c in constraints])
            out["F"] = np.array(F, dtype=float)
            if constraints:
                out["G"] = np.array(G, dtype=float)

    low, high = (np.array(side, dtype=float) for side in zip(*bounds))
    return DesignProblem(n_var=len(bounds), n_obj=len(objectives),
                         n_ieq_constr=len(constraints), xl=low, xu=high)


def _first_population(records, bounds, population: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    from regensus.studies.optimize import baseline_point

    low, high = (np.array(side, dtype=float) for side in zip(*bounds))
    sample = qmc.LatinHypercube(d=len(bounds), rng=np.random.default_rng(seed)).random(population)
    points = low + sample * (high - low)
    start = baseline_point(records.evaluation, bounds)
    if start is not None:
        points[0] = start
    return points


def nsga2_front(objectives, constraints, records, bounds, population: int, seed: int,
                baseline: dict):
    """Search two objectives with NSGA-II within the records' budget.

    Parameters
    ----------
    objectives : tuple of Objective
        The two objectives.
    constraints : tuple of Constraint
        The bounds on figures.
    records : object
        The optimization's records (:mod:`regensus.studies.optimize`): its ``evaluate``,
        ``rows``, ``figures``, ``parameters``, ``count`` and ``budget``.
    bounds : list of (float, float)
        The search space's bounds (log10 on a log axis).
    population : int
        NSGA-II's population (and offspring per generation).
    seed : int
        Seed of the first population and of NSGA-II.
    baseline : dict
        The baseline's figures.

    Returns
    -------
    best : int
        The index of the best record.
    front : pandas.DataFrame
        The feasible non-dominated designs: each varied key, then the 13 figures, best in
        the first objective first.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    generations = (records.budget - records.count) // population
    algorithm = NSGA2(pop_size=population,
                      sampling=_first_population(records, bounds, population, seed),
                      eliminate_duplicates=True)
    minimize(_problem(objectives, constraints, records, bounds, baseline), algorithm,
             ("n_gen", max(1, generations)), seed=seed, verbose=False)
    return _front(objectives, constraints, records, baseline)


def _front(objectives, constraints, records, baseline: dict):
    import pandas as pd

    from regensus.studies.objectives import violation

    columns = [FIGURE_NAMES.index(o.name) for o in objectives]
    candidates = range(1, records.count)
    feasible = [k for k in candidates if records.rows[k][-1] == 1.0
                and violation(constraints, records.figures(k), baseline) == 0]
    if not feasible:
        scores = [violation(constraints, records.figures(k), baseline)
                  if records.rows[k][-1] == 1.0 else np.inf for k in candidates]
        best = 1 + int(np.argmin(scores))
        return best, pd.DataFrame(columns=[*records.evaluation.keys, *FIGURE_NAMES])
    values = np.array([records.rows[k][columns] for k in feasible])
    on_front = [feasible[i] for i in pareto_front(values, [o.sense for o in objectives])]
    energies = {k: tuple(o.energy(float(records.rows[k][c])) for o, c in zip(objectives, columns))
                for k in on_front}
    ordered = sorted(on_front, key=lambda k: (energies[k], k))
    rows = [{**records.parameters(k), **records.figures(k)} for k in ordered]
    front = pd.DataFrame(rows, columns=[*records.evaluation.keys, *FIGURE_NAMES])
    front = front.drop_duplicates(subset=list(records.evaluation.keys)).reset_index(drop=True)
    return ordered[0], front.astype({n: float for n in FIGURE_NAMES})
