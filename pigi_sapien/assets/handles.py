"""Finding a door's handle the way a person would: a part named as a handle (by its mesh, its link's name
or the model's labels), else what stands proud of the door's surface near its free edge, else anywhere on
its outer face (a bar along the door's top); and how far it stands out of the surface around it.

PartNet-Mobility names visual parts (`handle-10`); the project's generated fridges do too. Some real
models leave the handle unnamed (`xx`); many sink it into a recess, so it stands out of the recess but
not of the door's rim; some doors have nothing to hold. Heights come from the door's relief map
(`assets/relief.py`): a cell's height above the median height of the door around it (holes and the space
beyond the door's edge count as deep). Whether a parallel gripper can hold what is found is decided by
fitting the fingers to the collision pieces (`motion/pull.py`); `pigi assets check` reports both.
"""

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy import ndimage

from pigi_sapien.assets.relief import Relief, relief_map

CELL = 0.003  # metres between the rays of the relief map
SURROUNDING = 0.08  # metres: the side of the window whose median height is the surface a handle stands on
MIN_PROUD = 0.008  # metres a part must stand out of the surface around it to count as a handle
MIN_AREA = 0.0001  # square metres a handle covers at least (1 cm x 1 cm)
FREE_EDGE = 0.5  # an unnamed part counts only in the half of the door away from the hinge
GRIP_SHARE = 0.7  # the hand goes where the handle stands out at least this share of its most


@dataclass(frozen=True)
class HandleFinding:
    point: np.ndarray  # grasp point: the handle's centre at its outermost height (model frame, model units)
    part: str  # the mesh part that is the handle ("" for none; unnamed geometry keeps the part's own name)
    proud: float  # metres the handle stands out of the surface around it (0 for none)
    note: str  # how it was found, or why there is none
    lo: np.ndarray  # the handle's box (model frame, model units): across the door, the cells it covers;
    hi: np.ndarray  # along the normal, from the surface around it to its outermost point


def _surrounding(relief: Relief, scale: float) -> np.ndarray:
    top = relief.top
    deep = np.where(np.isnan(top), np.nanmin(top), top)
    size = max(3, round(SURROUNDING / scale / relief.pitch))
    return np.asarray(ndimage.median_filter(deep, size=size, mode="nearest"))


def _finding(
    relief: Relief,
    cells: np.ndarray,
    proud: np.ndarray,
    scale: float,
    part: str,
    note: str,
    grip_within: np.ndarray | None = None,
) -> HandleFinding:
    i, j = np.nonzero(cells)
    height = float(np.nanmax(relief.top[cells]))
    rise = float(proud[cells].max())
    # Grasp where it stands out most (a bar on posts: the bar), at the middle of that part (of the cells in
    # `grip_within`, when given).
    grip = cells & (proud >= max(MIN_PROUD, GRIP_SHARE * rise))
    if grip_within is not None and (grip & grip_within).any():
        grip = grip & grip_within
    gi, gj = np.nonzero(grip) if grip.any() else (i, j)
    point = relief.point((gi.min() + gi.max() + 1) / 2, (gj.min() + gj.max() + 1) / 2, height)
    corners = np.array(
        [
            relief.point(a, b, h)
            for a in (i.min(), i.max() + 1)
            for b in (j.min(), j.max() + 1)
            for h in (height, height - rise / scale)
        ]
    )
    return HandleFinding(point, part, rise, note, corners.min(axis=0), corners.max(axis=0))


def find_handle(
    parts: list[tuple[str, trimesh.Trimesh]],
    hinge_point: np.ndarray,
    hinge_axis: np.ndarray,
    front: np.ndarray,
    scale: float,
) -> HandleFinding:
    """The handle among a shut door's parts (name, mesh in the model frame); `scale`: metres per unit."""
    relief = relief_map([m for _, m in parts], front, CELL / scale)
    proud = np.nan_to_num(relief.top - _surrounding(relief, scale), nan=0.0) * scale
    names = np.array([name.lower() for name, _ in parts] + [""])
    named = np.char.find(names[relief.part], "handle") >= 0  # part -1 (no hit) maps to ""
    if named.any():
        part = parts[int(np.bincount(relief.part[named]).argmax())][0]
        finding = _finding(relief, named, proud, scale, part, "")
        if finding.proud >= MIN_PROUD:
            return _noted(finding, f"part label {part!r}, {finding.proud * 1000:.0f} mm proud")
        return _noted(finding, f"part {part!r} stands only {finding.proud * 1000:.0f} mm proud: no grip", part="")

    centres = (
        relief.point(0.5, 0.5, 0.0)
        + (
            np.indices(relief.top.shape)[0][..., None] * relief.u
            + np.indices(relief.top.shape)[1][..., None] * relief.v
        )
        * relief.pitch
    )
    # Distance from the hinge across the door's face: square to the hinge axis and in the door's plane (the
    # relief's cells lie in a plane through the model's origin, not on the door, so the part along the
    # outward normal is left out).
    rel = centres - hinge_point
    normal = front / np.linalg.norm(front)
    rel = rel - (rel @ hinge_axis)[..., None] * hinge_axis - (rel @ normal)[..., None] * normal
    radial = np.linalg.norm(rel, axis=-1)
    filled = ~np.isnan(relief.top)
    reach = float(radial[filled].max())
    labels, count = ndimage.label((proud >= MIN_PROUD) & filled)
    min_cells = MIN_AREA / (relief.pitch * scale) ** 2
    blobs = [labels == k for k in range(1, count + 1)]
    blobs = [b for b in blobs if b.sum() >= min_cells]
    near = [b for b in blobs if float(radial[b].mean()) >= FREE_EDGE * reach]
    if near:
        blob = max(near, key=lambda b: float(radial[b].mean()))
        part = parts[int(np.bincount(relief.part[blob]).argmax())][0]
        finding = _finding(relief, blob, proud, scale, part, "")
        return _noted(finding, f"geometry: {finding.proud * 1000:.0f} mm proud near the free edge (part {part!r})")
    if blobs:  # elsewhere on the outer face (a bar along the top of a door): the largest, held at its outer end
        blob = max(blobs, key=lambda b: int(b.sum()))
        part = parts[int(np.bincount(relief.part[blob]).argmax())][0]
        middle = (float(radial[blob].min()) + float(radial[blob].max())) / 2
        finding = _finding(relief, blob, proud, scale, part, "", grip_within=blob & (radial >= middle))
        return _noted(finding, f"geometry: {finding.proud * 1000:.0f} mm proud away from the free edge (part {part!r})")
    # Nothing to hold: the door's free edge, at mid height, on its outer face (where a person would push).
    edge = filled & (radial >= 0.9 * reach)
    finding = _finding(relief, edge, np.zeros_like(proud), scale, "", "")
    return _noted(finding, "nothing stands proud of the door's outer face: no handle", part="")


def _noted(finding: HandleFinding, note: str, part: str | None = None) -> HandleFinding:
    return HandleFinding(
        finding.point, finding.part if part is None else part, finding.proud, note, finding.lo, finding.hi
    )
