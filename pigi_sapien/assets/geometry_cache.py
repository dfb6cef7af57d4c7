"""Derived model geometry kept on disk between processes.

Deriving a real fridge's geometry (hollow decomposition, compartments, door relief, handles) takes from
a few seconds to most of a minute, and every process (a benchmark worker, a test session, `pigi plan`)
would pay it again. The cache is keyed by everything the result depends on: the model's URDF, mesh,
label and metadata files, the size rule, trimesh's version and the source of the `assets` package that
derives it, so a change to any of them derives afresh. Entries are written atomically; two processes deriving the same
model write the same bytes.
"""

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import trimesh

from pigi_sapien.assets.geometry import Box, Door, ModelGeometry, Space, Surface, derive_geometry
from pigi_sapien.assets.kinds import SizeRule
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.paths import cache_dir

_SOURCES = sorted(Path(__file__).parent.glob("*.py"))  # the code that derives the geometry


def _key(model: PartNetModel, size: SizeRule | None) -> str:
    h = hashlib.sha1(trimesh.__version__.encode())
    for source in _SOURCES:
        h.update(source.read_bytes())
    for top in sorted(model.directory.iterdir()):  # the URDF, part labels (semantics), metadata
        if top.is_file():
            h.update(top.name.encode() + top.read_bytes())
    for link in model.urdf.links:
        for geometry in (*link.collisions, *link.visuals):
            if geometry.kind == "mesh":
                h.update(model.mesh_path(geometry).read_bytes())
    h.update(repr(size).encode())
    return h.hexdigest()[:20]


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


def _box(d: dict[str, Any] | None) -> Box | None:
    return Box(_tuples(d["lo"]), _tuples(d["hi"])) if d is not None else None


def from_dict(d: dict[str, Any]) -> ModelGeometry:
    """A ModelGeometry from `dataclasses.asdict` of one, read back from JSON (lists become tuples)."""
    plain = {k: _tuples(v) for k, v in d.items() if k not in ("bounds", "doors", "spaces", "surfaces", "rest_bounds")}
    doors = tuple(
        Door(**{k: _tuples(v) for k, v in door.items() if k != "handle_box"}, handle_box=_box(door["handle_box"]))
        for door in d["doors"]
    )
    spaces = tuple(
        Space(s["name"], s["link"], _box(s["box"]), _tuples(s["doors"]), s["opening"])  # type: ignore[arg-type]
        for s in d["spaces"]
    )
    surfaces = tuple(Surface(**{k: _tuples(v) for k, v in s.items()}) for s in d["surfaces"])
    return ModelGeometry(
        **plain,
        bounds=Box(_tuples(d["bounds"]["lo"]), _tuples(d["bounds"]["hi"])),
        doors=doors,
        spaces=spaces,
        surfaces=surfaces,
        rest_bounds=_box(d["rest_bounds"]),
    )


def cached_geometry(model: PartNetModel, size: SizeRule | None) -> ModelGeometry:
    """`derive_geometry(model, size)`, from the disk cache when this exact model and code derived it before."""
    path = cache_dir() / "geometry" / f"{model.category}_{model.model_id}_{_key(model, size)}.json"
    if path.is_file():
        try:
            return from_dict(json.loads(path.read_text()))
        except (ValueError, TypeError, KeyError):
            pass  # unreadable (e.g. written by a crashed process on a filesystem without atomic rename)
    geometry = derive_geometry(model, size)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")
    with os.fdopen(fd, "w") as sink:
        json.dump(dataclasses.asdict(geometry), sink)
    os.replace(tmp, path)
    return geometry
