"""Doors whose collision pieces overlap where they meet when shut.

Some models draw two doors that meet in the middle (French doors) a few millimetres too wide, so that their
panels overlap at the seam when both are shut. PhysX then pushes them apart while a scene settles: both
doors stood 5 degrees open in a synthetic model with a 5 mm overlap, while the problem says they are shut,
and a planner reaching for a handle where the door should be meets the door where it is (issue 32). A real
seam closes on a seal and the doors swing away from each other, so the simulation lets such pairs of links
pass through each other (`convex.simulation_urdf` writes them into the model's SRDF, which SAPIEN's loader
turns into collision groups), as the robot's SRDF does for links that touch by design.
"""

import itertools

import numpy as np
import trimesh

SEAM = 0.001  # metres: links of two doors overlapping deeper than this when shut ignore each other
_SAMPLES = 200  # surface points per piece tested against the other door's pieces (seeded)


def overlapping_links(pieces: dict[str, dict[str, list[trimesh.Trimesh]]], scale: float) -> tuple[tuple[str, str], ...]:
    """Pairs of links of different doors (door name -> link -> its collision pieces, model frame, all doors
    shut) whose pieces overlap by more than SEAM; `scale` is metres per model unit. Sorted, each pair sorted."""
    depth = SEAM / scale
    links = [(door, link, parts) for door, by_link in sorted(pieces.items()) for link, parts in sorted(by_link.items())]
    pairs = set()
    for (door_a, link_a, parts_a), (door_b, link_b, parts_b) in itertools.combinations(links, 2):
        if door_a != door_b and any(_overlap(a, b, depth) for a in parts_a for b in parts_b):
            pairs.add((min(link_a, link_b), max(link_a, link_b)))
    return tuple(sorted(pairs))


def _overlap(a: trimesh.Trimesh, b: trimesh.Trimesh, depth: float) -> bool:
    """Whether either convex piece reaches more than `depth` into the other."""
    lo, hi = np.maximum(a.bounds[0], b.bounds[0]), np.minimum(a.bounds[1], b.bounds[1])
    if np.any(hi - lo <= depth):
        return False  # their boxes do not overlap that deep
    return _inside(a, b) > depth or _inside(b, a) > depth


def _inside(a: trimesh.Trimesh, b: trimesh.Trimesh) -> float:
    """How deep a's vertices and surface samples reach into b's convex hull (0 when none does)."""
    hull = b.convex_hull
    offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])
    samples, _ = trimesh.sample.sample_surface(a, _SAMPLES, seed=0)
    points = np.concatenate([a.vertices, samples])
    inner = offsets[None, :] - points @ hull.face_normals.T  # >= 0 on the inner side of every face
    return float(max(0.0, inner.min(axis=1).max()))
