"""The catalog of models under a PartNet-Mobility root: kind, display name, split and size rule.

A root with a `catalog.json` (the project's `partnet_assets/`) lists its models; any other root (the
real PartNet-Mobility dataset, `../shared/partnet_mobility`) is scanned for `mobility.urdf` files and
every model it holds is in the "train" split with its kind's default size rule.
"""

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from pigi_sapien.assets.geometry import ModelGeometry
from pigi_sapien.assets.geometry_cache import cached_geometry
from pigi_sapien.assets.kinds import DEFAULT_SIZE, Kind, SizeRule, kind_of
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.errors import AssetError
from pigi_sapien.paths import REPO_DIR

SPLITS = ("train", "heldout", "unseen_category")


@dataclass(frozen=True)
class CatalogEntry:
    root: Path
    key: str  # "Category/model_id", the path under the root
    kind: Kind
    name: str  # object name stem in problems: "tomato", "fridge", "table"
    split: str
    size: SizeRule

    @property
    def path(self) -> Path:
        return self.root / self.key


def resolve_root(root: str | Path) -> Path:
    path = Path(root).expanduser()
    return path if path.is_absolute() else (REPO_DIR / path)


def _name_for(kind: Kind, category: str) -> str:
    if kind == "food":
        stem = category.lower().removeprefix("veggie").removeprefix("meat").removeprefix("food")
        return stem or "food"
    return kind


@lru_cache(maxsize=16)
def load_catalog(root: Path) -> tuple[CatalogEntry, ...]:
    root = root.resolve()
    if not root.is_dir():
        raise AssetError(f"{root}: asset root not found")
    listing = root / "catalog.json"
    entries = []
    if listing.is_file():
        return _read_listing(root, listing)
    for urdf in sorted(root.glob("**/mobility.urdf")):
        directory = urdf.parent
        key = str(directory.relative_to(root))
        category = _category(directory)
        try:
            kind = kind_of(category)
        except ValueError:
            continue  # categories the kitchens do not use
        entries.append(CatalogEntry(root, key, kind, _name_for(kind, category), "train", DEFAULT_SIZE[kind]))
    return tuple(entries)


def _read_listing(root: Path, listing: Path) -> tuple[CatalogEntry, ...]:
    """A `catalog.json`: {"models": [{"key", "kind", "name", "split", "size": {"measure", "target"}}, ...]}."""
    try:
        data = json.loads(listing.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise AssetError(f"{listing}: not a readable JSON catalog ({exc})") from None
    models = data.get("models") if isinstance(data, dict) else None
    if not isinstance(models, list):
        raise AssetError(f"{listing}: malformed catalog (expected an object with a 'models' list)")
    entries = []
    for i, item in enumerate(models):
        where = f"{listing}: malformed catalog entry models[{i}]"
        if not isinstance(item, dict):
            raise AssetError(f"{where}: expected an object, found {type(item).__name__}")
        for name in ("key", "kind", "name", "split"):
            if not isinstance(item.get(name), str):
                raise AssetError(f"{where}: field '{name}' must be a string")
        if item["kind"] not in DEFAULT_SIZE:
            raise AssetError(f"{where}: unknown kind {item['kind']!r} (known: {', '.join(DEFAULT_SIZE)})")
        size = item.get("size", {})
        try:
            measure, target = size.get("measure", "none"), float(size.get("target", 1.0))
        except (AttributeError, TypeError, ValueError):
            raise AssetError(f"{where}: field 'size' must be {{measure, target}}") from None
        if measure not in ("height", "longest", "none", "fridge") or not 0 < target < 100:
            raise AssetError(f"{where}: field 'size' needs measure height|longest|none|fridge and a target in metres")
        rule = SizeRule(measure, target)
        entries.append(CatalogEntry(root, item["key"], item["kind"], item["name"], item["split"], rule))
    return tuple(entries)


def _category(directory: Path) -> str:
    meta = directory / "meta.json"
    if meta.is_file():
        try:
            cat = json.loads(meta.read_text()).get("model_cat")
            if cat:
                return str(cat)
        except json.JSONDecodeError:
            pass
    return directory.parent.name


def find_entry(root: Path, key: str) -> CatalogEntry:
    for entry in load_catalog(root):
        if entry.key == key:
            return entry
    known = ", ".join(e.key for e in load_catalog(root)[:8])
    raise AssetError(f"unknown model id {key!r} under {root} (known: {known}, ...)")


def select(root: Path, kind: Kind, split: str, keys: list[str] | None) -> list[CatalogEntry]:
    """Models of one kind: the named keys, else every model of the split ("all" for every split)."""
    if keys is not None:
        if not keys:
            raise AssetError(f"the {kind} pool names no models")
        entries = [find_entry(root, k) for k in keys]
        for entry in entries:
            if entry.kind != kind:
                raise AssetError(f"model {entry.key!r} is a {entry.kind}, not a {kind}")
        return entries
    entries = [e for e in load_catalog(root) if e.kind == kind and (split == "all" or e.split == split)]
    if not entries:
        raise AssetError(f"no {kind} models in split {split!r} under {root}")
    return entries


@lru_cache(maxsize=256)
def load_model(path: Path) -> PartNetModel:
    return PartNetModel(path)


@lru_cache(maxsize=256)
def entry_geometry(entry: CatalogEntry) -> ModelGeometry:
    return cached_geometry(load_model(entry.path), entry.size)
