"""The CSV tables and JSON files of a run directory (docs/output.md).

The one reader of them in the repository: the user's package and the chart
scripts `cvd report` and `cvd study` run (compare/*.py, which import it from
the copy of this package the binary carries) read through it.
"""
import json

import numpy as np


def read_csv(path):
    """A comma-separated table of numbers with one header line.

    Returns a dict: column name -> 1-D float64 array (empty arrays for a
    table without rows). "nan" cells read as NaN.
    """
    path = str(path)
    with open(path) as f:
        header = f.readline().strip()
        if not header:
            raise ValueError(f"{path}: empty file, expected a header line")
        names = [h.strip() for h in header.split(",")]
        try:
            data = np.loadtxt(f, delimiter=",", dtype=np.float64, ndmin=2)
        except ValueError as e:
            raise ValueError(f"{path}: not a table of numbers ({e})") from None
    if data.size == 0:
        data = np.empty((0, len(names)))
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {data.shape[1]} columns, header names {len(names)}")
    return {name: data[:, k].copy() for k, name in enumerate(names)}


def read_json(path):
    with open(str(path)) as f:
        return json.load(f)


def scaled_by_maximum(values):
    """values / max |values| as a float64 array (a profile's shape, to overlay
    profiles of different loads); None when every value is 0 or there are none."""
    values = np.asarray(values, dtype=np.float64)
    top = float(np.max(np.abs(values))) if values.size else 0.0
    return values / top if top > 0 else None
