"""The CSV tables and JSON files of a run directory (docs/output.md)."""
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
