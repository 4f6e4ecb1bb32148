"""The tables of a design sweep: one tidy table, as CSV and as Parquet.

One row per design and model; the columns are ``model``, each varied key exactly as given
(``harvester.load_resistance_ohm``) and the 13 flat figures of merit
(:data:`regensus.solvers.merit.FLAT_NAMES`). A figure a model lacks (the quarter model's
pitch) is an empty CSV cell and a null in Parquet, never a number.

Parquet, not NetCDF: a sweep is not always a full grid (value lists, skipped designs,
several models with different figures), and a tidy table of any sweep is one row per
design and model, which Parquet holds as it is and :func:`pandas.read_parquet` reads back
directly; a gridded NetCDF file would need a fill value for every skipped design and a
model dimension over figures some models lack. The CSV carries the provenance record as
its ``# provenance: {...}`` line (:func:`regensus.output.files.write_csv`), the Parquet
file as JSON in its schema metadata under :data:`PARQUET_PROVENANCE_KEY`.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Sequence

import numpy as np

from regensus import atomic, checks
from regensus.output import provenance
from regensus.output.files import check_result, write_csv
from regensus.solvers.merit import FLAT_NAMES

__all__ = ["PARQUET_DESCRIPTION_KEY", "PARQUET_PROVENANCE_KEY", "read_sweep_parquet",
           "sweep_columns", "write_sweep_csv", "write_sweep_parquet"]

#: Schema metadata key of the provenance record (JSON) in a Parquet file.
PARQUET_PROVENANCE_KEY = "regensus_provenance"
#: Schema metadata key of the table's one-line description in a Parquet file.
PARQUET_DESCRIPTION_KEY = "regensus_description"


def sweep_columns(varied: Sequence[str]) -> list[str]:
    """The columns of a sweep table, in order.

    Parameters
    ----------
    varied : sequence of str
        The varied keys, as given (``"harvester.load_resistance_ohm"``).

    Returns
    -------
    list of str
        ``model``, the varied keys, then the 13 flat figure names.
    """
    return ["model", *varied, *FLAT_NAMES]


def _ordered(table, varied: Sequence[str]):
    """`table` with exactly the sweep columns, in order; a checked copy."""
    columns = sweep_columns(varied)
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise checks.invalid("sweep table", list(table.columns),
                             f"must have the column {missing[0]!r}")
    ordered = table[columns].reset_index(drop=True)
    numbers = {c: np.asarray(ordered[c], dtype=float) for c in columns[1:]}
    # NaN marks a figure a model lacks: the present values must be finite (and a power or
    # RMS non-negative), as in every other result file.
    check_result({c: v[~np.isnan(v)] if c in FLAT_NAMES else v for c, v in numbers.items()},
                 "sweep table")
    return ordered, numbers


def write_sweep_csv(path: str | Path, table, varied: Sequence[str], description: str) -> Path:
    """Write a sweep table as CSV (``#`` description and provenance lines first), atomically.

    Parameters
    ----------
    path : str or Path
        The CSV file (``sweep.csv``).
    table : pandas.DataFrame
        At least the columns of :func:`sweep_columns`; NaN where a model lacks a figure.
    varied : sequence of str
        The varied keys, as given.
    description : str
        What the table is (scenario, models), the first ``#`` line.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        A column is missing, or a value is not finite or a negative power or RMS; nothing
        is written then.
    """
    ordered, numbers = _ordered(table, varied)
    columns = {"model": [str(m) for m in ordered["model"]]}
    for name, values in numbers.items():
        # Exact floats (repr); an empty cell for a figure the model lacks.
        columns[name] = ["" if np.isnan(v) else float(v) for v in values]
    return write_csv(path, columns, description)


def write_sweep_parquet(path: str | Path, table, varied: Sequence[str], description: str) -> Path:
    """Write a sweep table as Parquet (pyarrow), the provenance in its schema metadata.

    Parameters
    ----------
    path : str or Path
        The Parquet file (``sweep.parquet``).
    table : pandas.DataFrame
        As for :func:`write_sweep_csv`.
    varied : sequence of str
        The varied keys, as given.
    description : str
        What the table is; stored under :data:`PARQUET_DESCRIPTION_KEY`.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        As :func:`write_sweep_csv`.
    OSError
        The write failed (its ``filename`` is `path`).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    ordered, numbers = _ordered(table, varied)
    arrays = [pa.array([str(m) for m in ordered["model"]], type=pa.string())]
    # A figure a model lacks is a null (pandas reads it as NaN), never a number.
    arrays += [pa.array(values, type=pa.float64(), mask=np.isnan(values))
               for values in numbers.values()]
    metadata = {PARQUET_DESCRIPTION_KEY: description}
    record = provenance.current()
    if record is not None:
        metadata[PARQUET_PROVENANCE_KEY] = json.dumps(record, sort_keys=True)
    arrow = pa.Table.from_arrays(arrays, names=sweep_columns(varied), metadata=metadata)
    buffer = io.BytesIO()
    pq.write_table(arrow, buffer)
    try:
        return atomic.atomic_write_bytes(path, buffer.getvalue())
    except OSError as exc:
        exc.filename = os.fspath(path)  # the message names the file that failed
        raise


def read_sweep_parquet(path: str | Path):
    """Read a sweep's Parquet file: its table, description and provenance record.

    Parameters
    ----------
    path : str or Path
        A ``sweep.parquet`` written by :func:`write_sweep_parquet`.

    Returns
    -------
    table : pandas.DataFrame
        The sweep table (NaN where a model lacks a figure).
    description : str or None
        The table's description.
    record : dict or None
        The provenance record (None when written outside a command).
    """
    import pandas as pd
    import pyarrow.parquet as pq

    metadata = pq.read_schema(path).metadata or {}
    text = metadata.get(PARQUET_PROVENANCE_KEY.encode())
    description = metadata.get(PARQUET_DESCRIPTION_KEY.encode())
    return (pd.read_parquet(path), None if description is None else description.decode(),
            None if text is None else json.loads(text))
