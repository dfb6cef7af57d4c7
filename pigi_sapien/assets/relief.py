"""A door's relief: how far its surface stands out along its outward normal, cell by cell across it.

A door is a slab with relief on its faces: a bar handle on the outside, a recess around a flush handle, a
raised rim, bins inside. One convex hull per part fills all of that (a handle in a recess becomes a flat
slab), so a gripper could never get its fingers round it. Rays cast along the normal through a grid of
cells across the door find, per cell, the outermost and innermost surface: the relief map. It gives
the door's collision pieces (one box per run of cells with the same span, `relief_boxes`) and the local
surface a handle stands out of (`assets/handles.py`).
"""

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class Relief:
    origin: np.ndarray  # corner of cell (0, 0) at height 0 (model units)
    u: np.ndarray  # unit axes across the door
    v: np.ndarray
    n: np.ndarray  # outward normal
    pitch: float
    top: np.ndarray  # (nu, nv) outermost surface along n, NaN where no part is
    bottom: np.ndarray  # (nu, nv) innermost surface along n
    part: np.ndarray  # (nu, nv) index of the part whose surface is outermost, -1 where none
    extent: np.ndarray  # the parts' extent across (u, v): the last cells reach past it

    def point(self, i: float, j: float, height: float) -> np.ndarray:
        """The model-frame point at cell coordinates (i, j) (cell centres at k + 0.5) and a height along n."""
        return self.origin + i * self.pitch * self.u + j * self.pitch * self.v + height * self.n


def _basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = normal / np.linalg.norm(normal)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u), n


def relief_map(parts: list[trimesh.Trimesh], normal: np.ndarray, pitch: float) -> Relief:
    """Cast one ray per cell along -normal through every part; record the outermost and innermost hits."""
    u, v, n = _basis(np.asarray(normal, dtype=float))
    mesh = trimesh.util.concatenate(parts)
    owner = np.concatenate([np.full(len(p.faces), k) for k, p in enumerate(parts)])
    vertices = np.asarray(mesh.vertices)
    across = np.stack([vertices @ u, vertices @ v], axis=1)
    lo, hi = across.min(axis=0), across.max(axis=0)
    shape = np.maximum(1, np.ceil((hi - lo) / pitch).astype(int))
    heights = vertices @ n
    origin = lo[0] * u + lo[1] * v
    i, j = np.meshgrid(np.arange(shape[0]) + 0.5, np.arange(shape[1]) + 0.5, indexing="ij")
    starts = origin + (i.ravel()[:, None] * u + j.ravel()[:, None] * v) * pitch + (heights.max() + pitch) * n
    hits, rays, triangles = trimesh.ray.ray_triangle.RayMeshIntersector(mesh).intersects_location(
        starts, np.tile(-n, (len(starts), 1)), multiple_hits=True
    )
    top = np.full(len(starts), np.nan)
    bottom = np.full(len(starts), np.inf)
    part = np.full(len(starts), -1)
    if len(hits):
        h = hits @ n
        order = np.argsort(-h)  # outermost first: the first hit per ray is its top
        rays_sorted, h_sorted, tri_sorted = rays[order], h[order], triangles[order]
        first = np.unique(rays_sorted, return_index=True)[1]
        top[rays_sorted[first]] = h_sorted[first]
        part[rays_sorted[first]] = owner[tri_sorted[first]]
        np.minimum.at(bottom, rays, h)
    bottom[np.isinf(bottom)] = np.nan
    return Relief(origin, u, v, n, pitch, top.reshape(shape), bottom.reshape(shape), part.reshape(shape), hi - lo)


def relief_boxes(relief: Relief, step: float, thickness: float) -> list[trimesh.Trimesh]:
    """Boxes covering the relief: each cell's span rounded outward to `step`, at least `thickness` thick,
    and cells of equal span merged into rectangles."""
    filled = ~np.isnan(relief.top)
    top = np.where(filled, np.ceil(np.nan_to_num(relief.top) / step), 0).astype(np.int64)
    bottom = np.where(filled, np.floor(np.nan_to_num(relief.bottom) / step), 0).astype(np.int64)
    least = int(np.ceil(thickness / step))
    bottom = np.minimum(bottom, top - least)
    key = np.where(filled, top * (1 << 20) + (bottom - top + (1 << 19)), -1)
    boxes = []
    for (i0, j0), (i1, j1) in greedy_rectangles(key, empty=-1):
        t, b = int(top[i0, j0]) * step, int(bottom[i0, j0]) * step
        # Cells are whole; the part is not: its last cells end at its edge (a door's pieces must not reach
        # below its bottom edge, into the table the fridge stands on).
        ends_u = (i0, min(i1, relief.extent[0] / relief.pitch))
        ends_v = (j0, min(j1, relief.extent[1] / relief.pitch))
        corners = np.array([relief.point(a, c, h) for a in ends_u for c in ends_v for h in (b, t)], dtype=float)
        boxes.append(trimesh.Trimesh(corners).convex_hull)
    return boxes


def greedy_rectangles(labels: np.ndarray, empty: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Cover the cells of a 2-D grid that are not `empty` with disjoint rectangles of one label each
    (inclusive lo, exclusive hi indices), growing each along the first axis, then the second."""
    left = labels.copy()
    out = []
    nu, nv = left.shape
    for i, j in zip(*np.nonzero(left != empty), strict=True):
        value = left[i, j]
        if value == empty:
            continue
        i1 = i + 1
        while i1 < nu and left[i1, j] == value:
            i1 += 1
        j1 = j + 1
        while j1 < nv and np.all(left[i:i1, j1] == value):
            j1 += 1
        left[i:i1, j:j1] = empty
        out.append(((int(i), int(j)), (int(i1), int(j1))))
    return out
