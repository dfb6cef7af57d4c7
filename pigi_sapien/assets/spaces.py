"""A fridge's interior spaces, one per compartment, each with the doors in front of it.

Derived from the collision pieces the simulation uses (body hollow-decomposed, doors shut), not from the
visual mesh: see `assets/cavities.py`. A compartment is kept when a food item fits in it and some door
covers its front; its doors are those whose shut panel covers a real share of its front face. Where a
level of a cavity holds no compartment, or no cavity is enclosed at all, `find_compartments` says why
(`why_not`), for `pigi assets check`.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from pigi_sapien.assets import cavities
from pigi_sapien.assets.convex import collision_pieces
from pigi_sapien.assets.partnet import PartNetModel

RASTER = 0.006  # metres per grid cell
MAX_CELLS = 200  # cells along the longest side at most (a coarser grid for very large models)
MIN_SIDE = 0.07  # metres: a compartment narrower, shallower or lower than this holds no food
MARGIN = 0.002  # metres the space keeps from the free region's faces
FRONT_SHARE = 0.2  # share of a compartment's front face a door must cover to front it
FLOOR_BAND = 4  # cells below a box within which the top of what it rests on is looked for
MIN_SUPPORT = 0.9  # share of a compartment's floor that must rest on a body piece


@dataclass(frozen=True)
class Compartment:
    lo: np.ndarray  # model root frame, model units
    hi: np.ndarray
    doors: tuple[str, ...]  # names of the doors in front of it
    cells: int  # size of the free region it was found in
    opening: float  # height of the clear way in through its front (`front_opening`), model units


def placed_pieces(
    model: PartNetModel,
    links: list[str],
    poses: dict[str, np.ndarray],
    hollow: bool,
    scale: float,
    normals: dict[str, tuple[float, float, float]],
) -> list[trimesh.Trimesh]:
    """The collision pieces of some links (as `convex.simulation_urdf` makes them) in the model's root frame."""
    out: list[trimesh.Trimesh] = []
    for link in links:
        normal = np.array(normals[link]) if link in normals else None
        for piece in collision_pieces(model, link, hollow, scale, normal):
            out.append(piece.copy().apply_transform(poses[link]))
    return out


def raster_pitch(extent: float, scale: float) -> float:
    """Grid cell size in model units: RASTER metres, or coarser for a model over MAX_CELLS cells long."""
    return max(RASTER / scale, extent / MAX_CELLS)


def find_compartments(
    body: list[trimesh.Trimesh],
    doors: dict[str, list[trimesh.Trimesh]],
    front: np.ndarray,
    scale: float,
    why_not: list[str] | None = None,
) -> list[Compartment]:
    """Compartments enclosed by the body's and the shut doors' pieces (model units; `scale` metres per
    unit): each level of each enclosed cavity, split between the doors in front of it. `why_not`, if
    given, gets a line for each level (or cavity, or the whole model) that holds none, saying why."""
    every = [*body, *(p for ps in doors.values() for p in ps)]
    extent = float(np.max(np.max([p.bounds[1] for p in every], axis=0) - np.min([p.bounds[0] for p in every], axis=0)))
    pitch = raster_pitch(extent, scale)
    grid = cavities.grid_around(every, pitch)
    occupied = cavities.occupancy(grid, every)
    inner = cavities.interior(occupied)
    side = MIN_SIDE / scale
    cells = max(1, int(side / pitch))
    door_bounds = {
        name: (np.min([p.bounds[0] for p in ps], axis=0), np.max([p.bounds[1] for p in ps], axis=0))
        for name, ps in doors.items()
    }
    notes: list[str] = [] if why_not is None else why_not
    bottom = float(min(p.bounds[0][2] for p in every))
    out = []
    regions = cavities.compartments(inner, cells**3)
    levels = 0

    def name(lo: np.ndarray, hi: np.ndarray) -> str:
        return _name(grid, lo, hi, bottom, scale)

    for region in regions:
        for level_lo, level_hi in _levels(region, occupied, cells, notes, name):
            levels += 1
            lo, hi = grid.box(level_lo, level_hi)
            lo[2] = _floor_top(body, lo, hi, pitch)
            level = name(level_lo, level_hi)
            fronted = behind_doors(lo, hi, door_bounds, front)
            if not fronted:
                notes.append(f"{level}: no door covers {FRONT_SHARE:.0%} of its front")
            for door, (blo, bhi) in fronted.items():
                blo, bhi = blo + MARGIN / scale, bhi - MARGIN / scale
                # A split between stacked doors where no partition is modelled leaves the upper part
                # over nothing: food put there would fall, so it is no compartment.
                part = f"{level}, behind {door} {_heights(blo, bhi, bottom, scale)}"
                if np.any(bhi - blo < side):
                    notes.append(f"{part}: {_size(bhi - blo, scale)}, under {MIN_SIDE * 100:.0f} cm")
                elif (share := support_share(body, blo, bhi, FLOOR_BAND * pitch)) < MIN_SUPPORT:
                    notes.append(f"{part}: {share:.0%} of its floor rests on the body's pieces")
                else:
                    opening = front_opening(body, blo, bhi, front, pitch)
                    out.append(Compartment(blo, bhi, (door,), int(region.sum()), opening))
    if not levels:
        notes.append(_no_cavity(body, grid, occupied, inner, scale))
    lateral = np.cross(np.array([0.0, 0.0, 1.0]), front)
    # Bottom first, then from the left as seen from outside.
    return sorted(out, key=lambda c: (round(float(c.lo[2]), 6), -float((c.lo + c.hi) @ lateral)))


def front_opening(body: list[trimesh.Trimesh], lo: np.ndarray, hi: np.ndarray, front: np.ndarray, step: float) -> float:
    """The tallest clear way in through a box's front: between its front face and the body's front face
    (`front`, the outward direction, along one axis), the longest run of heights at which most of the
    width is free of the body's pieces (a lip or a panel in front of a compartment lowers it; a post
    does not)."""
    axis = int(np.argmax(np.abs(front)))
    side = next(a for a in range(2) if a != axis)
    sign = float(np.sign(front[axis]))
    face = hi[axis] if sign > 0 else lo[axis]
    reach = max(max(p.bounds[0][axis] * sign, p.bounds[1][axis] * sign) for p in body)  # the body's front
    depths = np.arange(0.0, max(0.0, reach - face * sign) + step, step)
    heights = np.arange(lo[2], hi[2], step / 2)
    across = lo[side] + (np.arange(9) + 0.5) / 9 * (hi[side] - lo[side])
    d, z, y = np.meshgrid(depths, heights, across, indexing="ij")
    points = np.zeros((d.size, 3))
    points[:, axis] = face + sign * d.ravel()
    points[:, side], points[:, 2] = y.ravel(), z.ravel()
    inside = np.zeros(len(points), dtype=bool)
    for piece in body:
        near = np.all((points >= piece.bounds[0]) & (points <= piece.bounds[1]), axis=1)
        if near.any():
            inside[near] |= cavities.inside_convex(piece, points[near])
    blocked_across = inside.reshape(d.shape).any(axis=0)  # (height, across): blocked at some depth
    clear = blocked_across.mean(axis=1) <= 0.5
    best = run = 0
    for free in clear:
        run = run + 1 if free else 0
        best = max(best, run)
    return float(min(best * (step / 2), hi[2] - lo[2]))


def support_share(body: list[trimesh.Trimesh], lo: np.ndarray, hi: np.ndarray, depth: float, rays: int = 10) -> float:
    """Share of a box's floor (a rays x rays grid) that a body piece's top lies under, at most `depth` below."""
    u = (np.arange(rays) + 0.5) / rays
    x, y = np.meshgrid(lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1]), indexing="ij")
    xy = np.c_[x.ravel(), y.ravel()]
    supported = np.zeros(len(xy), dtype=bool)
    for piece in body:
        (plo, phi) = piece.bounds
        if phi[2] >= lo[2] - depth and plo[2] <= lo[2] and np.all(plo[:2] < hi[:2]) and np.all(phi[:2] > lo[:2]):
            top = cavities.top_under(piece, xy)
            supported |= (top >= lo[2] - depth) & (top <= lo[2] + 1e-9)
    return float(supported.mean())


def _floor_top(body: list[trimesh.Trimesh], lo: np.ndarray, hi: np.ndarray, pitch: float) -> float:
    """The top of the pieces a box rests on: the grid puts the box's bottom up to a cell above them."""
    tops = [
        float(p.bounds[1][2])
        for p in body
        if lo[2] - FLOOR_BAND * pitch <= p.bounds[1][2] <= lo[2] + 1e-9
        and np.all(p.bounds[0][:2] < hi[:2])
        and np.all(p.bounds[1][:2] > lo[:2])
    ]
    return max(tops, default=float(lo[2]))


def _levels(
    region: np.ndarray,
    occupied: np.ndarray,
    cells: int,
    notes: list[str],
    name: Callable[[np.ndarray, np.ndarray], str],
    most: int = 8,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Disjoint boxes of a compartment's free region, largest first, each resting on collision pieces
    (`_floor`) and at least `cells` along every axis: a shelf that does not span the compartment still
    makes two levels, and a box over a floor that steps down reaches down to it. Boxes that rest on too
    little, and the cavity's first box too small to be a level, go to `notes` (`name` names a box)."""
    left = region.copy()
    out: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(4 * most):
        if len(out) == most or not left.any():
            break
        lo, hi = cavities.largest_box(left)
        if np.any(hi - lo < cells):
            # A cavity as wide and deep (or tall) as a level but too low (or shallow) for food is a level
            # without a compartment; a slot or a gap between pieces is not worth a line.
            if not out and np.sum(hi - lo >= cells) >= 2:
                notes.append(f"{name(lo, hi)}: the cavity's largest free box, too small for food")
            break
        flo, fhi = _floor(left, occupied, lo, hi)
        if np.all(fhi - flo >= cells):
            out.append((flo, fhi))
            left[flo[0] : fhi[0], flo[1] : fhi[1], flo[2] : fhi[2]] = False
        elif np.all(flo == fhi):
            notes.append(f"{name(lo, hi)}: rests on no collision piece")
        else:
            notes.append(f"{name(lo, hi)}: its floor is stepped; the part on one level is {name(flo, fhi)}")
        left[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] = False  # not again, resting or not
    return out


def _size(size: np.ndarray, scale: float) -> str:
    return " x ".join(f"{100 * scale * float(v):.0f}" for v in size) + " cm"


def _heights(lo: np.ndarray, hi: np.ndarray, bottom: float, scale: float) -> str:
    return f"{scale * (lo[2] - bottom):.2f}-{scale * (hi[2] - bottom):.2f} m"


def _name(grid: cavities.Grid, lo: np.ndarray, hi: np.ndarray, bottom: float, scale: float) -> str:
    """A box of cells as a level: its heights above the model's lowest point and its size, in metres."""
    wlo, whi = grid.box(lo, hi)
    return f"level {_heights(wlo, whi, bottom, scale)} ({_size(whi - wlo, scale)})"


def _no_cavity(
    body: list[trimesh.Trimesh], grid: cavities.Grid, occupied: np.ndarray, inner: np.ndarray, scale: float
) -> str:
    """Why nothing a food item fits in is enclosed: the body's pieces fill its inside, or the outside
    reaches in (an opening wider than the two cells `cavities.interior` counts as shut)."""
    blo, bhi = np.min([p.bounds[0] for p in body], axis=0), np.max([p.bounds[1] for p in body], axis=0)
    lo = np.clip(grid.cell_of(blo), 0, None)
    hi = np.minimum(grid.cell_of(bhi) + 1, grid.shape)
    box = (slice(lo[0], hi[0]), slice(lo[1], hi[1]), slice(lo[2], hi[2]))
    free = float(np.mean(~occupied[box]))
    litres = 1000 * float(inner.sum()) * (grid.pitch * scale) ** 3
    gap = 2 * grid.pitch * scale * 1000
    if free < 0.1:
        return f"the body's collision pieces fill {1 - free:.0%} of its bounds: nothing is enclosed"
    if litres < 0.05:
        return (
            f"{free:.0%} of the body's bounds is free and none of it is enclosed with the doors shut: the outside "
            f"reaches in (an opening wider than {gap:.0f} mm)"
        )
    return (
        f"{free:.0%} of the body's bounds is free, {litres:.1f} litres of it enclosed with the doors shut (in "
        f"cavities too small for food); the outside reaches in to the rest (an opening wider than {gap:.0f} mm)"
    )


def _floor(region: np.ndarray, occupied: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A level's box resting on what is under it: below each column of the box the free cells of the
    region go down to a collision piece; the most common such floor, and the largest rectangle of columns
    standing on it, give the box (cells). A box can float over a floor that steps down, and food put
    down over the step would fall."""
    columns = region[lo[0] : hi[0], lo[1] : hi[1], : lo[2]]
    # The floor under each column: one above the highest cell below the box that is not free.
    blocked = ~columns
    depth = np.argmax(blocked[:, :, ::-1], axis=2)  # free cells straight below the box
    supported = (
        blocked.any(axis=2)
        & occupied[lo[0] : hi[0], lo[1] : hi[1], : lo[2]][
            np.arange(hi[0] - lo[0])[:, None], np.arange(hi[1] - lo[1])[None, :], np.maximum(lo[2] - 1 - depth, 0)
        ]
    )
    if not supported.any():
        return lo, lo  # nothing under it
    floor = lo[2] - depth
    level = int(np.bincount(floor[supported]).argmax())
    rect_lo, rect_hi = cavities.largest_box((supported & (floor == level))[..., None])
    return np.array([lo[0] + rect_lo[0], lo[1] + rect_lo[1], level]), np.array(
        [lo[0] + rect_hi[0], lo[1] + rect_hi[1], hi[2]]
    )


def behind_doors(
    lo: np.ndarray, hi: np.ndarray, doors: dict[str, tuple[np.ndarray, np.ndarray]], front: np.ndarray
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The part of a box behind each door that covers at least FRONT_SHARE of its front face. One door
    fronts all of it; neighbouring doors split it halfway between them (so stacked or side-by-side doors
    with no partition behind them still front separate compartments). A door's own edges do not cut the
    box: a floor below a door's bottom edge stays the floor."""
    across = [a for a in range(3) if abs(front[a]) < 0.5]  # the lateral axis and the vertical
    area = float(np.prod((hi - lo)[across]))
    fronting = {}
    for name, (dlo, dhi) in sorted(doors.items()):
        overlap = np.clip(np.minimum(hi, dhi) - np.maximum(lo, dlo), 0, None)
        if float(np.prod(overlap[across])) >= FRONT_SHARE * area:
            fronting[name] = (dlo, dhi)
    parts = {name: (lo.copy(), hi.copy()) for name in fronting}
    names = list(fronting)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            (alo, ahi), (blo, bhi) = fronting[a], fronting[b]
            # Split along the axis where the two doors stand apart the most, halfway between them.
            axis = max(across, key=lambda k: abs(float(alo[k] + ahi[k] - blo[k] - bhi[k])))
            first, second = (a, b) if alo[axis] + ahi[axis] < blo[axis] + bhi[axis] else (b, a)
            cut = (fronting[first][1][axis] + fronting[second][0][axis]) / 2
            parts[first][1][axis] = min(parts[first][1][axis], cut)
            parts[second][0][axis] = max(parts[second][0][axis], cut)
    return {name: box for name, box in parts.items() if np.all(box[1] > box[0])}


def free_share(box_lo: np.ndarray, box_hi: np.ndarray, pieces: list[trimesh.Trimesh], count: int = 4000) -> float:
    """Share of evenly spread points of a box (seeded) that lie inside none of the pieces."""
    rng = np.random.default_rng(0)
    points = rng.uniform(box_lo, box_hi, size=(count, 3))
    inside = np.zeros(count, dtype=bool)
    for piece in pieces:
        near = np.all((points >= piece.bounds[0]) & (points <= piece.bounds[1]), axis=1)
        if near.any():
            inside[near] |= cavities.inside_convex(piece, points[near])
    return 1.0 - float(inside.mean())
