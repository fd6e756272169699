"""A run directory of `cvd run`, `cvd demo` or a single stage (docs/design.md)."""
import pathlib

from .snapshot import read_snapshot
from .tables import read_csv, read_json


class Run:
    """Opens DIR and reads its files on demand.

        run = Run("demo-run")
        run.scene                   scene.resolved.toml as a dict
        run.snapshot("final")       dem/final.snap (also "initial")
        run.summary("dem")          dem/summary.json (also "fem", "fem_lattice", ...)
        run.metrics                 compare/metrics.json
        run.field("base")           cg/base.csv: x, y, z, s_xx ... s_yz (the response)
        run.field("base", "fem")    fem/base.csv, the FEM stress on the same grid
        run.profile("dem")          compare/profile_<plane>_dem.csv: r, value, count
        run.table("cg/base_force.csv")   any CSV of the directory
    """

    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"{self.path}: no such run directory")

    def file(self, relative):
        p = self.path / relative
        if not p.exists():
            raise FileNotFoundError(f"{p}: not in this run directory")
        return p

    @property
    def scene(self):
        import tomllib  # Python 3.11; only the scene needs it (the chart scripts import this package too)
        with open(self.file("scene.resolved.toml"), "rb") as f:
            return tomllib.load(f)

    def snapshot(self, which="final", verify=True):
        return read_snapshot(self.file(f"dem/{which}.snap"), verify=verify)

    def summary(self, stage="dem"):
        return read_json(self.file(f"{stage}/summary.json"))

    @property
    def metrics(self):
        return read_json(self.file("compare/metrics.json"))

    @property
    def plane(self):
        """The comparison's plane (compare.plane: "base" or "layer_K")."""
        try:
            return self.metrics["plane"]["plane"]
        except (FileNotFoundError, KeyError):
            return "base"

    def table(self, relative):
        return read_csv(self.file(relative))

    def field(self, grid, stage="cg"):
        return read_csv(self.file(f"{stage}/{grid}.csv"))

    def profile(self, source="dem", plane=None):
        return read_csv(self.file(f"compare/profile_{plane or self.plane}_{source}.csv"))

    def __repr__(self):
        return f"Run({str(self.path)!r})"
