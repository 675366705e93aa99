"""Triangle meshes in metres and exact plane cuts of them (the slicing of ``airfoil measure``).

A mesh file (STL, OBJ, PLY, GLB; read by trimesh, duplicate vertices merged) becomes a
:class:`MeshData`: vertices in metres, faces, and the mesh's unique edges with each face's three
edge indices. :func:`section_loops` cuts it by the plane ``coordinate[axis] = q``: a mesh edge
whose end points lie on both sides of the plane gives one section point (linear interpolation of
the edge; a vertex on the plane counts as above it, so every face is cut along 0 or 2 of its
edges), the two cut edges of each face are joined, and the joins chain into closed loops by the
mesh's own edge topology, without a distance tolerance. :func:`cut_section` keeps the outer loop
(the largest area) and counts the other bodies and the holes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.loft import MESH_SUFFIXES, UNITS, polygon_area

#: the largest mesh file read
MAX_MESH_BYTES = 200_000_000


@dataclass(frozen=True, eq=False)
class MeshData:
    """A triangle mesh in metres: ``vertices`` (V, 3), ``faces`` (F, 3), its unique edges
    ``edges`` (E, 2) and each face's three edge indices ``face_edges`` (F, 3) (edges v0v1, v1v2,
    v2v0); ``open_edges``: edges used by other than two faces (0 for a closed manifold)."""

    vertices: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    face_edges: np.ndarray
    open_edges: int
    source: str = ""

    @classmethod
    def from_arrays(cls, vertices, faces, scale_to_m: float = 1.0, source: str = "") -> "MeshData":
        """A mesh from arrays in any unit (``scale_to_m`` metres per unit); refuses an empty one."""
        v = np.asarray(vertices, dtype=float).reshape(-1, 3) * float(scale_to_m)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        where = {"path": source} if source else {"field": "mesh"}
        if len(f) == 0 or len(v) < 4:
            raise InputError("the mesh is empty (no triangles)", **where)
        if not np.all(np.isfinite(v)):
            raise InputError("the mesh has non-finite vertex coordinates", **where)
        if f.min() < 0 or f.max() >= len(v):
            raise InputError("the mesh has faces that refer to missing vertices", **where)
        f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
        if len(f) == 0:
            raise InputError("the mesh has only degenerate triangles", **where)
        e = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        uniq, inv, counts = np.unique(e, axis=0, return_inverse=True, return_counts=True)
        return cls(v, f, uniq, inv.reshape(-1, 3), int(np.sum(counts != 2)), source)

    @property
    def bounds(self) -> np.ndarray:
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])


def mesh_scale(units: str) -> float:
    """Metres per mesh unit of ``units`` (``mm`` or ``m``, any case)."""
    u = str(units).strip().lower()
    if u not in UNITS:
        raise InputError(f"units must be mm or m, not '{units}'", field="units")
    return 1.0 / UNITS[u]


def read_mesh(path, units: str = "mm") -> MeshData:
    """Read a triangle mesh file (STL, OBJ, PLY, GLB; trimesh) with lengths in ``units``
    (``mm`` or ``m``) into a :class:`MeshData` in metres (duplicate vertices merged).

    Raises :class:`InputError` naming the file when it is missing, not a mesh, or empty.
    """
    import io

    from airfoil_tool.fileio import read_regular

    scale = mesh_scale(units)
    p = Path(path)
    suf = p.suffix.lower()
    if suf not in MESH_SUFFIXES:
        raise InputError(f"not a mesh file: the name must end in {', '.join(MESH_SUFFIXES)}", path=p)
    data = read_regular(p, MAX_MESH_BYTES, "mesh file")
    if not data.strip():
        raise InputError("the mesh file is empty", path=p)
    if suf == ".stl":
        _check_stl(data, p)
    import trimesh

    try:
        obj = trimesh.load(io.BytesIO(data), file_type=suf[1:], force="mesh", process=True)
    except Exception as e:  # trimesh raises many types on malformed files
        msg = "" if isinstance(e, ImportError) else " ".join(str(e).split())[:120]
        raise InputError(f"not a mesh: cannot read it as {suf[1:].upper()}" + (f" ({msg})" if msg else ""),
                         path=p) from None
    verts = getattr(obj, "vertices", None)
    faces = getattr(obj, "faces", None)
    if verts is None or faces is None or len(faces) == 0:
        raise InputError("the mesh is empty (no triangles)", path=p)
    return MeshData.from_arrays(np.asarray(verts), np.asarray(faces), scale, source=str(p))


def _check_stl(data: bytes, p: Path) -> None:
    """Refuse bytes that are neither a binary STL (80-byte header, count n, 50 n bytes) nor an
    ASCII one (``solid`` ... ``facet``), and an STL without triangles."""
    import struct

    if len(data) >= 84:
        n = struct.unpack("<I", data[80:84])[0]
        if len(data) == 84 + 50 * n:
            if n == 0:
                raise InputError("the mesh is empty (no triangles)", path=p)
            return
    head = data.lstrip()[:5].lower()
    if head == b"solid":
        if b"facet" not in data:
            raise InputError("the mesh is empty (no triangles)", path=p)
        return
    raise InputError("not a mesh: neither a binary STL (84 + 50 n bytes) nor an ASCII STL "
                     "('solid ... facet ...')", path=p)


def as_mesh(mesh, units: str = "mm") -> MeshData:
    """A :class:`MeshData` from a path, a :class:`MeshData`, a loft
    :class:`~airfoil_tool.loft.WingMesh` (its own units) or any object with ``vertices`` and
    ``faces`` in ``units``."""
    if isinstance(mesh, MeshData):
        return mesh
    if isinstance(mesh, (str, Path)):
        return read_mesh(mesh, units)
    own = getattr(mesh, "units", None)
    scale = mesh_scale(own if isinstance(own, str) and own.lower() in UNITS else units)
    return MeshData.from_arrays(np.asarray(mesh.vertices), np.asarray(mesh.faces), scale)


def section_loops(mesh: MeshData, axis: int, q_m: float) -> list[np.ndarray]:
    """The closed loops (each ``(n, 3)``, metres, no repeated closing point) where the plane
    ``coordinate[axis] = q_m`` cuts the mesh (step 1 of the module docstring). A vertex on the
    plane counts as above it, so every face is cut along 0 or 2 of its edges."""
    v = mesh.vertices
    d = v[:, axis] - float(q_m)
    above = d >= 0
    e = mesh.edges
    cut = above[e[:, 0]] != above[e[:, 1]]
    if not np.any(cut):
        return []
    fe = mesh.face_edges
    fcut = cut[fe]
    two = fcut.sum(axis=1) == 2
    pairs = fe[two][fcut[two]].reshape(-1, 2)           # the two cut edges of each cut face
    ids = np.nonzero(cut)[0]
    node = np.full(len(e), -1, dtype=np.int64)
    node[ids] = np.arange(ids.size)
    a, b = node[pairs[:, 0]], node[pairs[:, 1]]
    e0, e1 = e[ids, 0], e[ids, 1]
    t = d[e0] / (d[e0] - d[e1])
    pts = v[e0] + t[:, None] * (v[e1] - v[e0])
    n = ids.size
    ends = np.concatenate([a, b])
    other = np.concatenate([b, a])
    deg = np.bincount(ends, minlength=n)
    loops = []
    if np.all(deg == 2):
        order = np.argsort(ends, kind="stable")
        nbr = other[order].reshape(n, 2)
        seen = np.zeros(n, dtype=bool)
        for s in range(n):
            if seen[s]:
                continue
            ring = [s]
            seen[s] = True
            prev, cur = -1, s
            while True:
                x0, x1 = nbr[cur]
                nxt = x1 if x0 == prev else x0
                if nxt == s or seen[nxt]:
                    break
                seen[nxt] = True
                ring.append(nxt)
                prev, cur = cur, nxt
            if len(ring) >= 3:
                loops.append(pts[ring])
        return [_dedupe(L) for L in loops if len(_dedupe(L)) >= 3]
    # an open mesh: follow the chains, keep the ones that close
    adj: dict[int, list[int]] = {}
    for i, j in zip(a.tolist(), b.tolist()):
        adj.setdefault(i, []).append(j)
        adj.setdefault(j, []).append(i)
    seen_set: set[int] = set()
    for s in adj:
        if s in seen_set or len(adj[s]) != 2:
            continue
        ring, prev, cur, closed = [s], -1, s, False
        seen_set.add(s)
        while True:
            nb = adj[cur]
            if len(nb) != 2:
                break
            nxt = nb[1] if nb[0] == prev else nb[0]
            if nxt == s:
                closed = True
                break
            if nxt in seen_set:
                break
            seen_set.add(nxt)
            ring.append(nxt)
            prev, cur = cur, nxt
        if closed and len(ring) >= 3:
            L = _dedupe(pts[ring])
            if len(L) >= 3:
                loops.append(L)
    return loops


def _dedupe(P: np.ndarray) -> np.ndarray:
    """Drop points that repeat the one before them (a cut through a vertex), cyclically."""
    if len(P) < 2:
        return P
    span = float(np.ptp(P, axis=0).max()) or 1.0
    step = np.linalg.norm(P - np.roll(P, 1, axis=0), axis=1)
    keep = step > 1e-12 * span
    if not np.any(keep):
        return P[:1]
    return P[keep]


def _inside(pt: np.ndarray, ring: np.ndarray) -> bool:
    """Point in polygon (even-odd ray casting along +x)."""
    x, y = ring[:, 0], ring[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    cross = (y > pt[1]) != (y2 > pt[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = x + (pt[1] - y) * (x2 - x) / (y2 - y)
    return bool(np.count_nonzero(cross & (xs > pt[0])) % 2)


def plane_axes(axis: int) -> tuple[int, int]:
    """The two in-plane axes (a, b) of a cut normal to ``axis``, with (a, b, axis) right-handed."""
    return (axis + 1) % 3, (axis + 2) % 3


@dataclass(frozen=True, eq=False)
class Cut:
    outer: np.ndarray        # (n, 3) the outer loop
    bodies: int              # loops not inside the outer one, plus the outer one
    holes: int


def cut_section(mesh: MeshData, axis: int, q_m: float) -> Cut | None:
    loops = section_loops(mesh, axis, q_m)
    if not loops:
        return None
    a, b = plane_axes(axis)
    flat = [L[:, [a, b]] for L in loops]
    areas = [abs(polygon_area(f)) for f in flat]
    k = int(np.argmax(areas))
    holes = sum(1 for i, f in enumerate(flat) if i != k and _inside(f[0], flat[k]))
    return Cut(loops[k], len(loops) - holes, holes)
