from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.assets.convex import collision_pieces, greedy_boxes, simulation_urdf
from pigi_sapien.assets.geometry import derive_geometry
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.assets.urdf import parse_urdf
from pigi_sapien.paths import PARTNET_ASSETS_DIR


def test_greedy_boxes_cover_exactly() -> None:
    rng = np.random.default_rng(0)
    grid = rng.random((9, 7, 5)) > 0.5
    covered = np.zeros_like(grid, dtype=int)
    for lo, hi in greedy_boxes(grid):
        covered[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] += 1
    assert np.array_equal(covered, grid.astype(int))


def test_hollow_real_fridge_body_keeps_its_cavity_free(shared_partnet: Path) -> None:
    model = PartNetModel(shared_partnet / "MiniFridge" / "10797")
    geometry = derive_geometry(model)
    space = geometry.spaces[0].box
    centre = space.center / geometry.scale  # pieces are in unscaled link units
    pieces = collision_pieces(model, "link_0", hollow=True, scale=geometry.scale)
    assert len(pieces) > 5
    poses = model.urdf.link_poses()
    inv = np.linalg.inv(poses["link_0"])
    local = (inv[:3, :3] @ centre) + inv[:3, 3]
    assert not any(p.contains([local])[0] for p in pieces), "a piece fills the fridge's interior"


def test_simulation_urdf_is_cached_and_parses() -> None:
    model = PartNetModel(PARTNET_ASSETS_DIR / "Fridge" / "fridge_05")
    geometry = derive_geometry(model)
    first = simulation_urdf(model, geometry.body_links, geometry.scale)
    assert simulation_urdf(model, geometry.body_links, geometry.scale) == first
    urdf = parse_urdf(first)
    assert [j.name for j in urdf.joints] == [j.name for j in model.urdf.joints]
    assert all(link.collisions for link in urdf.links if link.visuals)


def test_a_copy_of_a_model_elsewhere_gets_its_own_simulation_urdf(tmp_path: Path) -> None:
    """The cached URDF names visual meshes by absolute path: a copy (another clone) must not share it."""
    import shutil

    copy = tmp_path / "fridge_05"
    shutil.copytree(PARTNET_ASSETS_DIR / "Fridge" / "fridge_05", copy)
    original, copied = PartNetModel(PARTNET_ASSETS_DIR / "Fridge" / "fridge_05"), PartNetModel(copy)
    geometry = derive_geometry(original)
    first = simulation_urdf(original, geometry.body_links, geometry.scale)
    second = simulation_urdf(copied, geometry.body_links, geometry.scale)
    assert first != second and str(copy) in second.read_text() and str(copy) not in first.read_text()


def test_cached_voxel_boxes_are_the_computed_ones_bit_for_bit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A hollow body's boxes from the disk cache (second call) equal the ones computed (first call) and those
    of the voxeliser itself, exactly: the cache cannot change a collision piece, so no label changes."""
    import trimesh

    from pigi_sapien.assets import convex

    monkeypatch.setenv("PIGI_CACHE_DIR", str(tmp_path))
    # an open box (a fridge body without its front), as thin-walled as the real ones
    walls = [trimesh.creation.box(extents=e, transform=trimesh.transformations.translation_matrix(c))
             for e, c in (((0.5, 0.02, 0.8), (0, 0.24, 0)), ((0.5, 0.02, 0.8), (0, -0.24, 0)),
                          ((0.02, 0.5, 0.8), (-0.24, 0, 0)), ((0.5, 0.5, 0.02), (0, 0, 0.39)),
                          ((0.5, 0.5, 0.02), (0, 0, -0.39)))]  # fmt: skip
    mesh = trimesh.util.concatenate(walls)
    pitch = 0.012
    computed = convex._voxel_corners(mesh, pitch)
    first = convex._cached_voxel_corners(mesh, pitch)
    assert len(list((tmp_path / "voxels").iterdir())) == 1
    second = convex._cached_voxel_corners(mesh, pitch)
    assert computed.shape[0] > 10 and np.array_equal(first, computed) and np.array_equal(second, computed)
    assert second.dtype == np.float64
    boxes = convex.voxel_boxes(mesh, 1.0)  # scale 1: the pitch is VOXEL, as above
    assert np.allclose(np.array([b.bounds for b in boxes]), computed)
    (next((tmp_path / "voxels").iterdir())).write_bytes(b"broken")  # a damaged entry is computed again
    assert np.array_equal(convex._cached_voxel_corners(mesh, pitch), computed)
