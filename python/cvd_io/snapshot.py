"""The binary snapshot files dem/initial.snap and dem/final.snap.

Layout (little-endian, docs/output.md; written by dem/snapshot_io.cpp):

    char[8]   magic "CVDSNAP\\0"
    uint32    version (2; version 1 files lack the scene hash)
    uint32    byte-order marker 0x01020304
    uint64    content hash of the scene (version 2 only; 0: not recorded)
    float64   time
    int64     step
    uint64    n (particles), nc (pair contacts), nw (wall contacts)
    float64   position, velocity, omega, force, torque   each n x 3
    float64   radius, mass                               each n
    int32     contact i, contact j                       each nc
    float64   contact force, branch, point               each nc x 3
    uint8     contact sliding                            nc
    int32     wall-contact i, wall                       each nw
    float64   wall-contact force, branch, point          each nw x 3
    uint8     wall-contact sliding                       nw
    uint64    FNV-1a 64 checksum of every byte before it
"""
import numpy as np

MAGIC = b"CVDSNAP\0"
VERSION = 2
ENDIAN_MARKER = 0x01020304
WALL_NAMES = ("base", "xlo", "xhi", "ylo", "yhi")

_FNV_OFFSET = 1469598103934665603
_FNV_PRIME = 1099511628211
_MASK = (1 << 64) - 1


class SnapshotError(ValueError):
    """A snapshot file that is truncated, corrupt or of another version."""


def fnv1a64(data):
    """FNV-1a over bytes, as the writer computes it (one Python step per byte)."""
    h = _FNV_OFFSET
    for b in data:
        h = ((h ^ b) * _FNV_PRIME) & _MASK
    return h


class Snapshot:
    """One recorded state of the packing.

    Per particle (in the same order in every snapshot of a run): position,
    velocity, omega, force, torque (n x 3), radius, mass (n).
    Pair contacts, each listed once: contact_i, contact_j (indices),
    contact_force (the force on i from j), contact_branch (x_i - x_j),
    contact_point, contact_sliding (at the Coulomb limit).
    Wall contacts: wall_i, wall (index into WALL_NAMES), wall_force (on the
    particle), wall_branch (contact point to particle centre), wall_point,
    wall_sliding. scene_hash: the content hash of the scene the state was
    computed for (docs/run_directory.md), 0 when not recorded.
    """

    def __init__(self, **fields):
        self.__dict__.update(fields)

    @property
    def count(self):
        return self.position.shape[0]

    def __repr__(self):
        return (f"Snapshot(step={self.step}, time={self.time:g}, particles={self.count}, "
                f"contacts={self.contact_i.shape[0]}, wall_contacts={self.wall_i.shape[0]})")


class _Cursor:
    def __init__(self, buf, path, end):
        self.buf, self.path, self.pos, self.end = buf, path, 0, end

    def take(self, dtype, count, shape=None):
        dtype = np.dtype(dtype).newbyteorder("<")
        size = dtype.itemsize * count
        if size > self.end - self.pos:
            raise SnapshotError(f"{self.path}: truncated snapshot file")
        a = np.frombuffer(self.buf, dtype=dtype, count=count, offset=self.pos).astype(dtype.newbyteorder("="))
        self.pos += size
        return a.reshape(shape) if shape else a


def read_snapshot(path, verify=True):
    """Reads a .snap file into a Snapshot.

    verify=False skips the checksum (it costs about 2-3 s per 10 MB in
    pure Python); the structure is still checked.
    """
    path = str(path)
    with open(path, "rb") as f:
        buf = f.read()
    if len(buf) < len(MAGIC) + 8 or buf[:len(MAGIC)] != MAGIC:
        raise SnapshotError(f"{path}: not a cvd snapshot file")
    end = len(buf) - 8
    if verify:
        stored = int.from_bytes(buf[end:], "little")
        if fnv1a64(buf[:end]) != stored:
            raise SnapshotError(f"{path}: snapshot checksum mismatch (truncated or corrupt file)")
    c = _Cursor(buf, path, end)
    c.pos = len(MAGIC)
    version = int(c.take("u4", 1)[0])
    if version not in (1, VERSION):
        raise SnapshotError(f"{path}: unsupported snapshot version")
    if int(c.take("u4", 1)[0]) != ENDIAN_MARKER:
        raise SnapshotError(f"{path}: snapshot of another byte order")
    scene_hash = int(c.take("u8", 1)[0]) if version >= 2 else 0
    time = float(c.take("f8", 1)[0])
    step = int(c.take("i8", 1)[0])
    n, nc, nw = (int(v) for v in c.take("u8", 3))
    s = {"time": time, "step": step, "scene_hash": scene_hash}
    for name in ("position", "velocity", "omega", "force", "torque"):
        s[name] = c.take("f8", 3 * n, (n, 3))
    s["radius"] = c.take("f8", n)
    s["mass"] = c.take("f8", n)
    for prefix, count, second in (("contact", nc, "contact_j"), ("wall", nw, "wall")):
        s[prefix + "_i"] = c.take("i4", count)
        s[second] = c.take("i4", count)
        for name in ("force", "branch", "point"):
            s[f"{prefix}_{name}"] = c.take("f8", 3 * count, (count, 3))
        s[prefix + "_sliding"] = c.take("u1", count).astype(bool)
    if c.pos != end:
        raise SnapshotError(f"{path}: trailing bytes in snapshot file")
    for key in ("contact_i", "contact_j", "wall_i"):
        if s[key].size and (s[key].min() < 0 or s[key].max() >= n):
            raise SnapshotError(f"{path}: contact refers to a particle that does not exist")
    if s["wall"].size and (s["wall"].min() < 0 or s["wall"].max() >= len(WALL_NAMES)):
        raise SnapshotError(f"{path}: wall contact refers to a wall that does not exist")
    return Snapshot(**s)
