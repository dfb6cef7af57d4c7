from pathlib import Path

import pytest

from pigi_sapien.assets.catalog import load_catalog
from pigi_sapien.assets.geometry import derive_geometry
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.errors import AssetError
from pigi_sapien.paths import PARTNET_ASSETS_DIR, shared_partnet_dir
from tests.conftest import generated_model_dirs, real_model_dirs


def _check_geometry(directory: Path) -> None:
    model = PartNetModel(directory)
    entry = next((e for e in load_catalog(PARTNET_ASSETS_DIR) if e.path == directory), None)
    geometry = derive_geometry(model, entry.size if entry else None)
    size = geometry.bounds.size
    tallest = 1.9 if geometry.fridge_class == "full" else 1.3  # a full-size fridge stands 1.55-1.9 m tall
    assert size.min() > 0.005 and size.max() < tallest, f"unrealistic size {size}"
    if geometry.kind == "fridge":
        assert geometry.fridge_class in ("mini", "full")
        assert 1 <= len(geometry.doors) <= 3
        assert geometry.spaces, "a fridge must have an interior space"
        lo, hi = geometry.bounds.lo, geometry.bounds.hi
        for space in geometry.spaces:
            assert all(lo[i] - 1e-6 <= space.box.lo[i] < space.box.hi[i] <= hi[i] + 1e-6 for i in range(3))
            assert any(s.space == space.name for s in geometry.surfaces)
        for door in geometry.doors:
            assert door.lower <= door.closed <= door.upper
            assert door.open_limit != door.closed
            # The handle lies on the front of the closed fridge.
            assert geometry.front is not None
            axis = max(range(2), key=lambda i: abs(geometry.front[i]))  # type: ignore[index]
            extreme = hi[axis] if geometry.front[axis] > 0 else lo[axis]
            assert abs(door.handle[axis] - extreme) < 0.05 * size.max()
    if geometry.kind == "table":
        assert len(geometry.surfaces) == 1
        assert abs(geometry.surfaces[0].z - geometry.bounds.hi[2]) < 1e-3


@pytest.mark.parametrize("directory", generated_model_dirs(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_loads_every_generated_model(directory: Path) -> None:
    _check_geometry(directory)


@pytest.mark.skipif(shared_partnet_dir() is None, reason="../shared/partnet_mobility is not present")
@pytest.mark.parametrize("directory", real_model_dirs(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_loads_every_real_model(directory: Path) -> None:
    _check_geometry(directory)


def test_real_fridge_semantics(shared_partnet: Path) -> None:
    model = PartNetModel(shared_partnet / "MiniFridge" / "11709")
    assert model.category == "Refrigerator"
    geometry = derive_geometry(model)
    assert len(geometry.doors) == 3
    assert all(abs(d.upper - 1.57) < 0.01 for d in geometry.doors)
    assert geometry.fridge_class == "mini" and 0.45 <= geometry.bounds.size[2] <= 0.95  # a mini fridge's height


def test_food_category_from_folder(shared_partnet: Path) -> None:
    model = PartNetModel(shared_partnet / "VeggiePotato" / "00001")
    assert model.category == "VeggiePotato"
    assert derive_geometry(model).kind == "food"


def test_missing_directory_is_an_asset_error(tmp_path: Path) -> None:
    with pytest.raises(AssetError, match="not found"):
        PartNetModel(tmp_path / "nothing")


def test_semantics_naming_a_missing_link(tmp_path: Path) -> None:
    src = PARTNET_ASSETS_DIR / "Food" / "tomato"
    (tmp_path / "m").mkdir()
    for f in ("mobility.urdf", "meta.json"):
        (tmp_path / "m" / f).write_text((src / f).read_text())
    (tmp_path / "m" / "semantics.txt").write_text("link_9 hinge door\n")
    with pytest.raises(AssetError, match="link_9"):
        PartNetModel(tmp_path / "m")
