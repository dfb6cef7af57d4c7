"""Compartments of a fridge from its collision pieces: the cavities that body and closed doors enclose.

The pieces the simulation and the planner use (`assets/convex.py`) are rasterised onto a grid: a cell is
occupied when a piece covers its centre or any of the piece's surface points falls in it (so thin walls
and shelves count). Free cells that the outside cannot reach with the doors shut are the interior; each
connected part of it is a compartment (a freezer's partition or a full-width shelf separates two), and
its space is the largest axis-aligned box of free cells in it. Every space is therefore free of the
body's collision geometry by construction, whatever the visual mesh looks like.
"""

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy import ndimage

SURFACE_SPACING = 0.5  # surface points per cell edge, inverted: one point at most every half cell


@dataclass(frozen=True)
class Grid:
    origin: np.ndarray  # corner of cell (0, 0, 0)
    pitch: float
    shape: tuple[int, int, int]

    def centres(self) -> np.ndarray:
        index = np.indices(self.shape).reshape(3, -1).T
        return self.origin + (index + 0.5) * self.pitch

    def cell_of(self, points: np.ndarray) -> np.ndarray:
        return np.floor((points - self.origin) / self.pitch).astype(int)

    def box(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World bounds of the cells lo..hi-1."""
        return self.origin + lo * self.pitch, self.origin + hi * self.pitch


def grid_around(pieces: list[trimesh.Trimesh], pitch: float, pad: int = 2) -> Grid:
    lo = np.min([p.bounds[0] for p in pieces], axis=0) - pad * pitch
    hi = np.max([p.bounds[1] for p in pieces], axis=0) + pad * pitch
    shape = np.ceil((hi - lo) / pitch).astype(int)
    return Grid(lo, pitch, (int(shape[0]), int(shape[1]), int(shape[2])))


def surface_points(mesh: trimesh.Trimesh, spacing: float) -> np.ndarray:
    """Points on every triangle no farther than `spacing` apart (a barycentric lattice), and the vertices."""
    triangles = np.asarray(mesh.triangles)
    edges = np.maximum(
        np.linalg.norm(triangles[:, 1] - triangles[:, 0], axis=1),
        np.linalg.norm(triangles[:, 2] - triangles[:, 0], axis=1),
    )
    steps = np.ceil(edges / spacing).astype(int)
    out = [np.asarray(mesh.vertices)]
    for n in np.unique(steps[steps > 1]):
        tri = triangles[steps == n]
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = i + j <= n
        a, b = i[keep] / n, j[keep] / n  # lattice coordinates, shared by the triangles of this size
        points = tri[:, None, 0] + a[None, :, None] * (tri[:, None, 1] - tri[:, None, 0])
        points += b[None, :, None] * (tri[:, None, 2] - tri[:, None, 0])
        out.append(points.reshape(-1, 3))
    return np.concatenate(out)


def inside_convex(mesh: trimesh.Trimesh, points: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """Which points lie inside a convex piece (its hull's half-spaces)."""
    hull = mesh.convex_hull
    normals = np.asarray(hull.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.triangles)[:, 0])
    inside = np.ones(len(points), dtype=bool)
    for n, d in zip(normals, offsets, strict=True):
        inside &= points @ n <= d + tolerance
    return inside


def top_under(mesh: trimesh.Trimesh, xy: np.ndarray) -> np.ndarray:
    """The height of a convex piece's top above each (x, y); -inf where a vertical line misses it."""
    hull = mesh.convex_hull
    normals = np.asarray(hull.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.triangles)[:, 0])
    # Along the line (x, y, z) each face bounds z: from above where it faces up, from below where down.
    room = offsets[None, :] - xy @ normals[:, :2].T  # n_z * z <= room
    up, down, side = normals[:, 2] > 1e-9, normals[:, 2] < -1e-9, np.abs(normals[:, 2]) <= 1e-9
    top = np.min(room[:, up] / normals[up, 2], axis=1, initial=np.inf)
    bottom = np.max(room[:, down] / normals[down, 2], axis=1, initial=-np.inf)
    inside = (bottom <= top) & np.all(room[:, side] >= -1e-12, axis=1)
    return np.where(inside, top, -np.inf)


def occupancy(grid: Grid, pieces: list[trimesh.Trimesh]) -> np.ndarray:
    """Cells that some piece covers, even partly (see the module's docstring)."""
    occupied = np.zeros(grid.shape, dtype=bool)
    shape = np.array(grid.shape)
    for piece in pieces:
        lo = np.clip(grid.cell_of(piece.bounds[0]), 0, shape - 1)
        hi = np.clip(grid.cell_of(piece.bounds[1]) + 1, 1, shape)
        index = np.indices(hi - lo).reshape(3, -1).T + lo
        centres = grid.origin + (index + 0.5) * grid.pitch
        hit = index[inside_convex(piece, centres)]
        occupied[hit[:, 0], hit[:, 1], hit[:, 2]] = True
        cells = np.clip(grid.cell_of(surface_points(piece, SURFACE_SPACING * grid.pitch)), 0, shape - 1)
        occupied[cells[:, 0], cells[:, 1], cells[:, 2]] = True
    return occupied


def interior(occupied: np.ndarray) -> np.ndarray:
    """Free cells the outside cannot reach. Gaps of up to two cells (a door's clearance) count as shut:
    the flood from the grid's border runs through the free cells at least one cell from any piece."""
    clear = ~ndimage.binary_dilation(occupied, structure=ndimage.generate_binary_structure(3, 1))
    labels, _ = ndimage.label(clear)
    border = np.unique(
        np.concatenate([labels[[0, -1]].ravel(), labels[:, [0, -1]].ravel(), labels[:, :, [0, -1]].ravel()])
    )
    outside = np.isin(labels, border[border > 0])
    # Free cells on the grid's border are outside too: a face lying on a cell boundary can leave the two
    # cells of padding next to it all within one cell of a piece, hence not clear, and never flooded.
    edge = np.ones(occupied.shape, dtype=bool)
    edge[1:-1, 1:-1, 1:-1] = False
    outside |= edge & ~occupied
    # Grow the outside back over the free cells next to the pieces that the flood kept clear of.
    # (26-connected: the flood's clearance also kept it off the edges and corners between two walls)
    outside = ndimage.binary_dilation(outside, structure=ndimage.generate_binary_structure(3, 3)) & ~occupied
    return ~occupied & ~outside


def compartments(inner: np.ndarray, min_cells: int) -> list[np.ndarray]:
    """The connected parts of the interior with at least `min_cells` cells, largest first."""
    labels, count = ndimage.label(inner)
    sizes = ndimage.sum(inner, labels, range(1, count + 1))
    order = np.argsort(-sizes)
    return [labels == i + 1 for i in order if sizes[i] >= min_cells]


def largest_box(region: np.ndarray, seeds: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """A large axis-aligned box of cells inside `region` (lo inclusive, hi exclusive): grown one face at a
    time from the cells deepest inside the region, the largest of a few such growths."""
    depth = ndimage.distance_transform_cdt(np.pad(region, 1), metric="taxicab")[1:-1, 1:-1, 1:-1]
    flat = np.argsort(-depth, axis=None)[:seeds]
    best = (np.zeros(3, dtype=int), np.zeros(3, dtype=int))
    for cell in np.array(np.unravel_index(flat, region.shape)).T:
        lo, hi = _grow(region, cell.copy(), cell + 1)
        if np.prod(hi - lo) > np.prod(best[1] - best[0]):
            best = (lo, hi)
    return best


def _grow(region: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    shape = np.array(region.shape)
    grown = True
    while grown:
        grown = False
        for axis in range(3):
            for side in (0, 1):
                a, b = lo.copy(), hi.copy()
                if side == 0:
                    if a[axis] == 0:
                        continue
                    a[axis] -= 1
                    b[axis] = a[axis] + 1
                else:
                    if b[axis] == shape[axis]:
                        continue
                    a[axis] = b[axis]
                    b[axis] += 1
                if region[a[0] : b[0], a[1] : b[1], a[2] : b[2]].all():
                    if side == 0:
                        lo[axis] -= 1
                    else:
                        hi[axis] += 1
                    grown = True
    return lo, hi
