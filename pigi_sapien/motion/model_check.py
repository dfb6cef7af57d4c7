"""Whether a model can be planned with, and why not (`pigi assets check`): per fridge, its doors and how
each handle was found and whether the hand fits it, its compartments and the doors in front of them,
how much of each space is free of the body's collision pieces, its scale, and a verdict.

Everything is computed from the model's files and its collision pieces (as the simulation builds them),
without a scene, so it runs on any PartNet-Mobility root.
"""

from dataclasses import dataclass, field

import numpy as np

from pigi_sapien.assets.catalog import CatalogEntry, entry_geometry, load_model
from pigi_sapien.assets.geometry import shut_pieces
from pigi_sapien.assets.spaces import free_share
from pigi_sapien.motion.handle_fit import HandleGrasp, fit_handle
from pigi_sapien.robot.model import FETCH

MIN_FREE = 0.999  # a space with more of its volume inside the body's pieces than this allows is reported


@dataclass
class DoorReport:
    name: str
    joint: str
    swing: tuple[float, float]  # closed angle, open limit (radians)
    handle: str  # how it was found
    grip: str  # "fits (closes to 12 mm)" or why the hand cannot hold it
    pullable: bool


@dataclass
class SpaceReport:
    name: str
    size: tuple[float, float, float]  # metres
    floor: float  # metres above the model's lowest point
    doors: tuple[str, ...]
    free: float  # share of its volume outside the body's collision pieces
    opening: float  # metres: the tallest clear way in through its front
    hand: bool  # tall and open enough for Fetch's hand to reach in level and set food down (`FETCH.hand_room`)


@dataclass
class ModelReport:
    key: str
    kind: str
    scale: float
    size: tuple[float, float, float]  # metres, closed
    doors: list[DoorReport] = field(default_factory=list)
    spaces: list[SpaceReport] = field(default_factory=list)
    not_spaces: list[str] = field(default_factory=list)  # levels that hold no compartment, and why
    verdict: str = "plannable"

    @property
    def plannable(self) -> bool:
        return self.verdict == "plannable"


def check_model(entry: CatalogEntry) -> ModelReport:
    geometry = entry_geometry(entry)
    size = tuple(float(v) for v in geometry.bounds.size)
    report = ModelReport(entry.key, geometry.kind, geometry.scale, size)  # type: ignore[arg-type]
    if geometry.kind != "fridge":
        return report
    model = load_model(entry.path)
    body, door_pieces = shut_pieces(model, geometry)
    s = geometry.scale
    assert geometry.front is not None
    front = np.array(geometry.front)
    for door in geometry.doors:
        fit = fit_handle([np.asarray(p.vertices) * s for p in door_pieces[door.name]], door, front, np.eye(4))
        grip = f"fits (closes to {2000 * fit.closed:.0f} mm)" if isinstance(fit, HandleGrasp) else fit
        swing = (door.closed, door.open_limit)
        report.doors.append(
            DoorReport(door.name, door.joint, swing, door.handle_note, grip, isinstance(fit, HandleGrasp))
        )
    for space in geometry.spaces:
        free = free_share(np.array(space.box.lo) / s, np.array(space.box.hi) / s, body)
        floor = space.box.lo[2] - geometry.bounds.lo[2]
        w, d, h = (float(v) for v in space.box.size)
        hand = space.reach_height >= FETCH.hand_room
        report.spaces.append(SpaceReport(space.name, (w, d, h), floor, space.doors, free, space.opening, hand))
    report.not_spaces = list(geometry.space_notes)
    report.verdict = _verdict(report)
    return report


def _verdict(report: ModelReport) -> str:
    if not report.spaces:
        return "no compartment a food item fits in"
    crowded = [s.name for s in report.spaces if s.free < MIN_FREE]
    if crowded:
        return f"collision pieces inside {', '.join(crowded)}"
    pullable = {d.name for d in report.doors if d.pullable}
    reachable = [s.name for s in report.spaces if set(s.doors) & pullable]
    if reachable and not any(s.hand for s in report.spaces if s.name in reachable):
        return f"no compartment behind a door the hand can pull is tall enough for the hand ({FETCH.hand_room:.2f} m)"
    if not reachable:
        reasons = "; ".join(f"{d.name}: {d.grip}" for d in report.doors)
        return f"no door the hand can pull open ({reasons})"
    return "plannable"


def format_report(report: ModelReport) -> str:
    w, d, h = report.size
    lines = [
        f"{report.key}  ({report.kind}, scale {report.scale:.3g}, {w:.2f} x {d:.2f} x {h:.2f} m): {report.verdict}"
    ]
    for door in report.doors:
        lines.append(
            f"  {door.name} ({door.joint}, {door.swing[0]:.2f} -> {door.swing[1]:.2f} rad): handle {door.handle}; "
            f"hand {door.grip}"
        )
    for space in report.spaces:
        sx, sy, sz = space.size
        lines.append(
            f"  {space.name}: {sx:.2f} x {sy:.2f} x {sz:.2f} m, floor {space.floor:.2f} m, behind "
            f"{', '.join(space.doors)}, {100 * space.free:.1f}% free of the body's pieces, "
            + f"opening {space.opening:.2f} m, "
            + ("room for the hand" if space.hand else f"too low for the hand ({FETCH.hand_room:.2f} m)")
        )
    lines += [f"  no compartment: {note}" for note in report.not_spaces]
    return "\n".join(lines)
