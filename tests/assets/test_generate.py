import filecmp
import json
from pathlib import Path

from pigi_sapien.assets.catalog import load_catalog
from pigi_sapien.assets.generate import generate_all
from pigi_sapien.paths import PARTNET_ASSETS_DIR
from pigi_sapien.storage.guard import MARKER, read_marker


def test_generator_reproduces_committed_assets(tmp_path: Path) -> None:
    generate_all(tmp_path)
    committed = sorted(p.relative_to(PARTNET_ASSETS_DIR) for p in PARTNET_ASSETS_DIR.rglob("*") if p.is_file())
    fresh = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    assert committed == sorted([*fresh, Path(MARKER)])  # the marker says pigi wrote the root
    committed.remove(Path(MARKER))
    assert read_marker(PARTNET_ASSETS_DIR)["files"] == [str(p) for p in fresh]  # type: ignore[index]
    _, mismatch, errors = filecmp.cmpfiles(PARTNET_ASSETS_DIR, tmp_path, [str(p) for p in committed], shallow=False)
    assert not mismatch and not errors


def test_catalog_counts_and_splits() -> None:
    entries = load_catalog(PARTNET_ASSETS_DIR)
    by_kind = {k: [e for e in entries if e.kind == k] for k in ("fridge", "food", "table", "stapler")}
    assert [len(by_kind[k]) for k in ("fridge", "food", "table", "stapler")] == [9, 11, 10, 5]
    assert sum(e.split == "heldout" for e in by_kind["food"]) == 3
    assert sum(e.split == "heldout" for e in by_kind["fridge"]) == 3
    assert all(e.split == "unseen_category" for e in by_kind["stapler"])
    heights = sorted(json.loads(e.path.joinpath("meta.json").read_text())["height"] for e in by_kind["table"])
    assert heights[0] == 0.5 and heights[-1] == 0.9


def test_scanning_a_real_root(shared_partnet: Path) -> None:
    entries = load_catalog(shared_partnet)
    kinds = {e.kind for e in entries}
    assert {"fridge", "food", "stapler", "bottle"} <= kinds
