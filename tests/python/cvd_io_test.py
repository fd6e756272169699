"""The Python reader (python/cvd_io) on a run directory made by `cvd run`.

Checks the reader against sources that do not share its code: the .vtp that
the same run wrote (read by VTK), the counts and wall forces in
dem/summary.json, the lattice's particle count 2 n^2 layers, the branch
vectors against the positions, the packing's vertical equilibrium, and a
profile parsed by the csv module (and its shape scaled by the maximum, as
the study pages draw it). A corrupt or truncated snapshot must be
refused. Usage: cvd_io_test.py CVD_BINARY WORK_DIR
"""
import csv
import json
import math
import pathlib
import shutil
import subprocess
import sys

import numpy as np

import cvd_io

SCENE = """name = "python_reader"
[box]
n = 3
layers = 4
[dem]
settle_ke_tol = 1e-10
relax_ke_tol = 1e-12
force_tol = 1e-4
threads = 1
[cg]
spacing = 0.25
[fem]
enabled = false
[compare]
report = false
"""
N_SIDE, LAYERS, FORCE_TOL = 3, 4, 1e-4

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def vtp_points(path):
    import vtk  # Debian's python3-vtk9: an independent reader of the same run
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    pd = r.GetOutput()
    return vtk_to_numpy(pd.GetPoints().GetData()), vtk_to_numpy(pd.GetPointData().GetArray("radius"))


def main(cvd, work):
    work = pathlib.Path(work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    (work / "scene.toml").write_text(SCENE)
    out = work / "run"
    p = subprocess.run([cvd, "run", str(work / "scene.toml"), "-o", str(out)], capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
        sys.exit("cvd run failed")

    run = cvd_io.Run(out)
    summary = run.summary("dem")
    final = run.snapshot("final")
    initial = run.snapshot("initial")
    expected = 2 * N_SIDE * N_SIDE * LAYERS
    check(final.count == expected == summary["particles"] == initial.count,
          f"particles: reader {final.count}, summary {summary['particles']}, lattice {expected}")
    check(final.step == summary["steps"], f"final step {final.step} == summary steps {summary['steps']}")
    check(initial.step < final.step, "the initial snapshot precedes the final one")
    # The snapshots' headers record the scene hash dem/summary.json records (docs/run_directory.md).
    check(f"{final.scene_hash:016x}" == f"{initial.scene_hash:016x}" == summary["scene_hash"],
          f"scene hash: snapshots {final.scene_hash:016x}, {initial.scene_hash:016x}, summary {summary['scene_hash']}")

    final_vtp = out / "dem" / "particles_final.vtp"
    pts, radius = vtp_points(final_vtp)
    check(pts.shape == final.position.shape and np.array_equal(pts, final.position),
          f"positions equal those of {final_vtp.name} read by VTK")
    check(np.array_equal(radius, final.radius), "radii equal the .vtp's")
    check(np.all(final.mass == 1.0) and np.all(final.radius == 0.5), "unit mass, diameter 1")

    pairs, walls = summary["contacts_final"]["pairs"], summary["contacts_final"]["walls"]
    check(final.contact_i.size == pairs and final.wall_i.size == walls,
          f"contacts {final.contact_i.size}/{final.wall_i.size} == summary {pairs}/{walls}")
    branch = final.position[final.contact_i] - final.position[final.contact_j]
    check(np.max(np.abs(branch - final.contact_branch)) < 1e-12, "pair branch vectors are x_i - x_j")
    worst_wall = 0.0
    for w, name in enumerate(cvd_io.snapshot.WALL_NAMES):
        received = -final.wall_force[final.wall == w].sum(axis=0)
        ref = np.array(summary["wall_forces"][name]["final"])
        worst_wall = max(worst_wall, float(np.max(np.abs(received - ref))))
    check(worst_wall < 1e-9, f"per-wall force sums equal summary.json's (worst {worst_wall:.1e} mg)")
    # Vertical equilibrium at rest: the walls carry the weight and the load.
    load = summary["load"]["force"]
    carried = -final.wall_force[:, 2].sum()
    weight = final.mass.sum()  # g = 1
    check(abs(-carried - (weight + load)) < expected * FORCE_TOL,
          f"walls carry weight + load: {-carried:.6f} vs {weight + load:.6f} mg")

    # A profile against the csv module.
    prof_path = out / "compare" / f"profile_{run.plane}_dem.csv"
    with open(prof_path, newline="") as f:
        rows = list(csv.reader(f))
    prof = run.profile("dem")
    check(list(prof) == rows[0], f"profile columns {list(prof)} == {rows[0]}")
    same = all(len(prof[c]) == len(rows) - 1 and
               all((math.isnan(float(r[k])) and math.isnan(v)) or float(r[k]) == v
                   for r, v in zip(rows[1:], prof[c]))
               for k, c in enumerate(rows[0]))
    check(same and len(rows) > 2, f"{prof_path.name}: {len(rows) - 1} rows equal the csv module's")
    # The shape the study pages overlay: the profile over its largest magnitude.
    top = max(abs(float(r[1])) for r in rows[1:])
    shape = cvd_io.scaled_by_maximum(prof["value"])
    check(shape is not None and len(shape) == len(rows) - 1 and
          all(v == float(r[1]) / top for v, r in zip(shape, rows[1:])) and max(abs(shape)) == 1.0,
          "profile scaled by its maximum == the csv module's values over their largest magnitude")
    check(cvd_io.scaled_by_maximum([0.0, -0.0]) is None and cvd_io.scaled_by_maximum([]) is None,
          "a profile of zeros (or none) has no shape")
    check(run.metrics == json.loads((out / "compare" / "metrics.json").read_text()), "metrics.json as a dict")
    field = run.field(run.plane)
    check(field["s_zz"].size > 0 and set("x y z s_xx s_yy s_zz s_xy s_xz s_yz".split()) <= set(field),
          f"cg/{run.plane}.csv columns")
    box = run.scene["box"]
    check(box["nx"] == box["ny"] == N_SIDE and box["layers"] == LAYERS, f"scene.resolved.toml parsed: box {box}")

    # Damaged files are refused.
    data = (out / "dem" / "final.snap").read_bytes()
    bad = bytearray(data)
    bad[len(bad) // 2] ^= 0x40
    (work / "flipped.snap").write_bytes(bytes(bad))
    (work / "short.snap").write_bytes(data[:-100])
    for name in ("flipped.snap", "short.snap"):
        try:
            cvd_io.read_snapshot(work / name)
            check(False, f"{name} refused")
        except cvd_io.SnapshotError as e:
            check("checksum" in str(e) or "truncated" in str(e), f"{name} refused: {e}")

    shutil.rmtree(work, ignore_errors=True)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
