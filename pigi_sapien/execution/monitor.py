"""What an executed segment did, against what the plan says it does: the checks that name where and why an
execution failed (a slip, a push, a door that did not follow, a grasp that missed, tracking lag).

Every check reads the simulator's state (poses, joint angles, contacts), at the end of each segment; the
robot's contacts with the scene are read at every control step. Contacts the plan expects: the hand and
wrist (`FETCH.holding_links`) with the door a pull or push next to the segment moves, and with the food the
hand holds, closes on or lets go of. Every other contact of the robot with the scene is reported.
"""

from dataclasses import dataclass, field

import numpy as np
import sapien

from pigi_sapien.execution.plan_folder import Hold, PlanFolder, TimedSegment
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import BuiltScene, robot_links
from pigi_sapien.world.goal_state import touching
from pigi_sapien.world.sampler import object_geometry

DOOR_TOLERANCE = 0.1  # rad: a pulled door ends this close to the planned angle; other doors move less
KNOCK = 0.02  # metres a food no one holds may move in a segment
SLIP = 0.02  # metres a held food may move in the hand
PLACE_TOLERANCE = 0.03  # metres from the planned placement a placed food may rest
LAG = {"base": 0.03, "torso": 0.02, "arm": 0.05}  # largest tracking error (m or rad) that is not lag
CONTACT_IMPULSE = 1e-3  # N s in one simulation step: lighter touches are not reported


@dataclass
class Contact:
    robot_link: str
    obstacle: str
    segment: int  # where it first happened
    kind: str
    impulse: float  # the largest in one step (N s)


@dataclass
class SegmentOutcome:
    index: int
    kind: str
    ok: bool
    note: str
    tracking: dict[str, float] = field(default_factory=dict)  # largest error per joint group in the segment


class Monitor:
    def __init__(self, built: BuiltScene, folder: PlanFolder) -> None:
        self.built = built
        self.folder = folder
        self.links = robot_links(built.robot)
        self.robot_ids = {link.entity.per_scene_id: name for name, link in self.links.items()}
        self.owner = {e.per_scene_id: name for name, ents in built.segments.items() for e in ents}
        self.gripper = self.links[FETCH.end_effector]
        self.contacts: dict[tuple[str, str], Contact] = {}
        self.holds = list(folder.holds)
        self.hold: Hold | None = None
        self.in_hand: sapien.Pose | None = None  # the held food in the gripper's frame, measured at the grasp
        self._doors: dict[str, float] = {}
        self._foods: dict[str, np.ndarray] = {}

    # -- the state the checks compare ----------------------------------------------------------------------

    def door_angles(self) -> dict[str, float]:
        """Every door's angle now, by segment name ("fridge1:door2")."""
        out = {}
        for name, art in self.built.articulations.items():
            obj = self.built.spec.object(name)
            if obj.kind != "fridge":
                continue
            q = art.get_qpos()
            joints = [j.name for j in art.active_joints]
            for door in object_geometry(obj).doors:
                index = next(i for i, j in enumerate(joints) if j == door.joint or j.endswith(f"_{door.joint}"))
                out[f"{name}:{door.name}"] = float(q[index])
        return out

    def door_name(self, fridge: str, joint: str) -> str:
        door = next(d for d in object_geometry(self.built.spec.object(fridge)).doors if d.joint == joint)
        return f"{fridge}:{door.name}"

    def food_positions(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(actor.pose.p, dtype=float) for name, actor in self.built.actors.items()}

    def in_gripper(self, food: str) -> sapien.Pose:
        return self.gripper.entity_pose.inv() * self.built.actors[food].pose

    # -- per segment ---------------------------------------------------------------------------------------

    def _near(self, segment: TimedSegment, before: int = 1) -> list[TimedSegment]:
        """The segment and its neighbours (`before` segments back, one ahead)."""
        return list(self.folder.segments[max(0, segment.index - before) : segment.index + 2])

    def begin(self, segment: TimedSegment) -> None:
        self._doors = self.door_angles()
        self._foods = self.food_positions()
        if segment.held and (self.hold is None or self.hold.food != segment.held):
            self.hold = self.holds.pop(0) if self.holds else None

    def step(self, segment: TimedSegment) -> None:
        """Record the robot's contacts with the scene that the plan does not expect."""
        near = self._near(segment)
        doors = {self.door_name(s.door[0], s.door[1]) for s in near if s.door is not None}
        foods = {s.held for s in near if s.held}
        for contact in self.built.scene.get_contacts():
            a, b = (body.entity.per_scene_id for body in contact.bodies)
            link, other = (self.robot_ids.get(a), b) if a in self.robot_ids else (self.robot_ids.get(b), a)
            obstacle = self.owner.get(other)
            if link is None or obstacle is None:
                continue  # not the robot, or the robot and the ground or itself
            if link in FETCH.holding_links and (obstacle in doors or obstacle in foods):
                continue
            impulse = float(sum(np.linalg.norm(p.impulse) for p in contact.points))
            if impulse < CONTACT_IMPULSE:
                continue
            key = (link, obstacle)
            if key in self.contacts:
                self.contacts[key].impulse = max(self.contacts[key].impulse, impulse)
            else:
                self.contacts[key] = Contact(link, obstacle, segment.index, segment.kind, impulse)

    def end(self, segment: TimedSegment, tracking: dict[str, float]) -> SegmentOutcome:
        note = self._check(segment)
        lag = [f"{g} {tracking[g]:.3f}" for g, limit in LAG.items() if tracking.get(g, 0.0) > limit]
        if note is None and lag:
            return SegmentOutcome(segment.index, segment.kind, True, "tracking lag: " + ", ".join(lag), tracking)
        return SegmentOutcome(segment.index, segment.kind, note is None, note or "", tracking)

    def _check(self, segment: TimedSegment) -> str | None:
        nxt = self.folder.segments[segment.index + 1] if segment.index + 1 < len(self.folder.segments) else None
        doors = self.door_angles()
        moved_doors = {self.door_name(s.door[0], s.door[1]) for s in self._near(segment) if s.door is not None}
        if segment.door is not None:
            name = self.door_name(segment.door[0], segment.door[1])
            planned = segment.door[3]
            if abs(doors[name] - planned) > DOOR_TOLERANCE:
                return (
                    f"the door did not follow the hand: {name} at {np.degrees(doors[name]):.0f} deg, "
                    f"planned {np.degrees(planned):.0f} deg"
                )
        for name, angle in doors.items():
            if name not in moved_doors and abs(angle - self._doors.get(name, angle)) > DOOR_TOLERANCE:
                swing = np.degrees(angle - self._doors[name])
                return f"a push: {name} swung {swing:+.0f} deg (the plan does not move it)"
        # A food is handled from the close before its hold to the rise after it is let go (it settles).
        handled = {s.held for s in self._near(segment, before=2) if s.held}
        for name, position in self.food_positions().items():
            if name not in handled and float(np.linalg.norm(position - self._foods[name])) > KNOCK:
                moved = float(np.linalg.norm(position - self._foods[name]))
                return f"a push: {name} moved {moved * 100:.1f} cm (no one holds it)"
        fingers = set(FETCH.gripper.finger_links)
        if segment.kind == "close" and nxt is not None:
            if nxt.held:
                touched = touching(self.built, nxt.held)
                if not fingers <= touched:
                    which = ", ".join(sorted(touched & fingers)) or "no finger"
                    return f"the grasp missed {nxt.held}: {which} touches it"
                self.in_hand = self.in_gripper(nxt.held)
            elif nxt.door is not None:
                door = self.door_name(nxt.door[0], nxt.door[1])
                touched = touching(self.built, door)
                if not touched & fingers:
                    return f"the hand did not close on {door}'s handle"
        if segment.held and self.in_hand is not None:
            touched = touching(self.built, segment.held)
            if not fingers <= touched:
                return f"slip: {segment.held} fell out of the hand"
            shift = self.in_gripper(segment.held).p - self.in_hand.p
            if float(np.linalg.norm(shift)) > SLIP:
                return f"slip: {segment.held} moved {float(np.linalg.norm(shift)) * 100:.1f} cm in the hand"
        if segment.kind == "release":
            self.in_hand = None
        if segment.kind == "retreat" and self.hold is not None and self.hold.placement is not None and not segment.held:
            prev = self.folder.segments[segment.index - 1] if segment.index > 0 else None
            if prev is not None and prev.kind == "rise":
                offset = self.placement_offset(self.hold)
                self.hold = None
                if offset > PLACE_TOLERANCE:
                    return f"the food did not stay where it was put: {offset * 100:.1f} cm from the planned placement"
        return None

    def placement_offset(self, hold: Hold) -> float:
        assert hold.placement is not None
        return float(np.linalg.norm(np.asarray(self.built.actors[hold.food].pose.p) - np.asarray(hold.placement.p)))
