"""The on-disk geometry cache gives back exactly what deriving gives, and derives afresh when the model changes."""

import shutil
from pathlib import Path

import pytest

from pigi_sapien.assets import geometry_cache
from pigi_sapien.assets.geometry import derive_geometry
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.paths import PARTNET_ASSETS_DIR


@pytest.fixture
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setattr(geometry_cache, "cache_dir", lambda: tmp_path / "cache")
    return tmp_path / "cache" / "geometry"


def test_a_cached_geometry_equals_the_derived_one(private_cache: Path) -> None:
    model = PartNetModel(PARTNET_ASSETS_DIR / "Fridge" / "fridge_05")
    derived = derive_geometry(model)
    first = geometry_cache.cached_geometry(model, None)  # derives and writes
    assert len(list(private_cache.glob("*.json"))) == 1
    second = geometry_cache.cached_geometry(model, None)  # reads
    assert first == derived and second == derived and hash(second) == hash(derived)


def test_a_changed_model_or_size_rule_is_derived_afresh(private_cache: Path, tmp_path: Path) -> None:
    copy = tmp_path / "Fridge" / "fridge_05"
    shutil.copytree(PARTNET_ASSETS_DIR / "Fridge" / "fridge_05", copy)
    geometry_cache.cached_geometry(PartNetModel(copy), None)
    urdf = copy / "mobility.urdf"
    urdf.write_text(urdf.read_text().replace('upper="', 'upper="0.5" data-old="', 1))
    changed = geometry_cache.cached_geometry(PartNetModel(copy), None)
    assert len(list(private_cache.glob("*.json"))) == 2
    assert changed == derive_geometry(PartNetModel(copy)) and changed.doors[0].upper == pytest.approx(0.5)
