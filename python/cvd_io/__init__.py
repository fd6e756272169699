"""Read cvd's outputs into numpy arrays and Python dicts.

    import cvd_io
    run = cvd_io.Run("demo-run")
    p = run.profile("dem")            # compare/profile_base_dem.csv as arrays
    snap = run.snapshot("final")      # dem/final.snap: positions, contacts, ...

Pure Python and numpy. The file formats are described in docs/output.md.
cvd_io.pages (not imported here; needs matplotlib) holds what the chart
pages of `cvd report` and `cvd study` share.
"""
from .snapshot import Snapshot, SnapshotError, read_snapshot
from .tables import read_csv, read_json, scaled_by_maximum
from .run import Run

__all__ = ["Run", "Snapshot", "SnapshotError", "read_snapshot", "read_csv", "read_json",
           "scaled_by_maximum"]
