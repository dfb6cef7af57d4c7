"""Seeded sampling of kitchen problems: task config + seed (+ attempt) -> `SceneSpec`.

Pure geometry on the models' derived data; no simulator. Fridges sit on tables facing the robot, food
rests in fridge compartments or on table tops, doors are shut half the time (else at a uniform angle
in their outward range), table models (heights 0.5-0.9 m) and poses are random, and so is the robot's
base. The same (config, seed, attempt) always gives the same spec.
"""

import math

import numpy as np

from pigi_sapien.assets.catalog import CatalogEntry, entry_geometry, find_entry, resolve_root, select
from pigi_sapien.assets.geometry import ModelGeometry, Space
from pigi_sapien.config.task import ModelPool, TaskConfig
from pigi_sapien.errors import ConfigError, PigiError, SceneError
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.framing import box_corners, door_edge, framed_eye, to_world
from pigi_sapien.world.spec import CameraSpec, GoalSpec, ModelRef, ObjectSpec, Pose, RobotSpec, SceneSpec

TABLE_GAP = 0.35
FRIDGE_REACH = 0.6  # food in a fridge sits in the front 60% of its compartment, within an arm's reach
Rect = tuple[np.ndarray, np.ndarray]
# (table name, top lo xy, top hi xy, top z, footprints of the fridges on it)
TableTop = tuple[str, np.ndarray, np.ndarray, float, list[Rect]]
FOOD_CLEARANCE = 0.012
DROP = 0.002  # metres above its support that food is put down (collision pieces are coarser than meshes)
# A door the hand cannot pull (no handle) lets it in only when it stands out of the way: turned so far that
# its leaf, seen from in front, covers at most half its width (cos 60 deg = 0.5). A door ajar by a few
# degrees leaves no way in for the arm, and without a handle nothing opens it further.
OUT_OF_THE_WAY = math.radians(60.0)


def _rot(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _footprint(geometry: ModelGeometry, x: float, y: float, yaw: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.array(geometry.bounds.lo[:2]), np.array(geometry.bounds.hi[:2])
    corners = np.array([[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]]) @ _rot(yaw).T
    corners += (x, y)
    return corners.min(axis=0), corners.max(axis=0)


class _Sampler:
    def __init__(self, config: TaskConfig, seed: int, attempt: int) -> None:
        self.config = config
        self.rng = np.random.default_rng([seed, attempt])
        self.objects: list[ObjectSpec] = []
        self.placed: list[tuple[np.ndarray, float, str]] = []  # food (xy, radius, support)
        self.counts: dict[str, int] = {}
        self.foods: list[CatalogEntry] = []
        self.stations: list[Rect] = []  # footprints of what stands on the floor beside the tables (fridges)

    def pool(self, pool: ModelPool, kind: str) -> list[CatalogEntry]:
        assets = self.config.assets
        root = resolve_root(pool.root or assets.root)
        return select(root, kind, pool.split or assets.split, pool.models)  # type: ignore[arg-type]

    def pick(self, entries: list[CatalogEntry]) -> CatalogEntry:
        return entries[int(self.rng.integers(len(entries)))]

    def name(self, stem: str) -> str:
        self.counts[stem] = self.counts.get(stem, 0) + 1
        return f"{stem}{self.counts[stem]}"

    def ref(self, entry: CatalogEntry, pool: ModelPool) -> ModelRef:
        return ModelRef(pool.root or self.config.assets.root, entry.key)

    def place_food(
        self,
        foods: list[CatalogEntry],
        support: str,
        lo: np.ndarray,
        hi: np.ndarray,
        z: float,
        frame: tuple[np.ndarray, float],
        max_height: float,
        facing: float | None = None,
    ) -> bool:
        """Sample a food pose inside a rectangle given in a support frame (origin xy, yaw).

        With `facing` (a world yaw: a fridge's front), the food's long side points along it within
        0.4 rad, as food is stored in a fridge; a gripper coming through the door can then close across
        its narrow side. Otherwise the yaw is uniform (the robot can walk round a table)."""
        entry = self.pick(foods)
        geometry = entry_geometry(entry)
        bounds = geometry.rest_bounds or geometry.bounds  # the model turned onto a stable face (at rest)
        size = bounds.size
        if size[2] > max_height:
            return False
        radius = float(np.hypot(size[0], size[1])) / 2
        a, b = lo + radius + FOOD_CLEARANCE, hi - radius - FOOD_CLEARANCE
        if np.any(a >= b):
            return False
        origin, frame_yaw = frame
        for _ in range(30):
            local = self.rng.uniform(a, b)
            xy = origin + _rot(frame_yaw) @ local
            if any(np.linalg.norm(xy - p) < radius + r + FOOD_CLEARANCE for p, r, _ in self.placed):
                continue
            if facing is None:
                yaw = float(self.rng.uniform(-math.pi, math.pi))
            else:
                long_axis = 0.0 if size[0] >= size[1] else math.pi / 2  # in the food's own frame
                flip = math.pi * float(self.rng.integers(2))
                yaw = facing - long_axis + flip + float(self.rng.uniform(-0.4, 0.4))
            center = np.array(bounds.center[:2])  # model origin may not be its centre
            xy_origin = xy - _rot(yaw) @ center
            pose = Pose.resting(float(xy_origin[0]), float(xy_origin[1]), z - bounds.lo[2] + DROP, yaw, geometry.rest)
            self.objects.append(
                ObjectSpec(self.name(entry.name), "food", self.ref(entry, self.config.assets.foods), pose, support)
            )
            self.placed.append((xy, radius, support))
            return True
        return False

    def fridge(self, entry: CatalogEntry, pose: Pose, support: str | None) -> None:
        """Add a fridge at `pose` (on `support`, a table, or the floor for None), its doors shut or ajar,
        and the food the task puts in it."""
        scene = self.config.scene
        g = entry_geometry(entry)
        assert g.front is not None
        doors = []
        for door in g.doors:
            closed = self.rng.random() < scene.door_closed_probability
            value = door.closed if closed else float(self.rng.uniform(door.closed, door.open_limit))
            doors.append((door.name, value))
        fname = self.name("fridge")
        yaw = pose.yaw
        self.objects.append(
            ObjectSpec(fname, "fridge", self.ref(entry, self.config.assets.fridges), pose, support, tuple(doors))
        )
        foods = self.foods
        for space in g.spaces:
            floor = next(s for s in g.surfaces if s.space == space.name)
            height = space.box.size[2]
            floor_lo, floor_hi = _front_part(np.array(floor.lo), np.array(floor.hi), g.front, FRIDGE_REACH)
            wanted = int(self.rng.integers(scene.foods_per_fridge[0], scene.foods_per_fridge[1] + 1))
            for placed in range(wanted):
                if not self.place_food(
                    foods,
                    f"{fname}:{space.name}",
                    floor_lo,
                    floor_hi,
                    pose.p[2] + floor.z,
                    (np.array(pose.p[:2]), yaw),
                    height - 0.015,
                    facing=yaw + math.atan2(g.front[1], g.front[0]),
                ):
                    # Food that does not fit is never dropped silently: this attempt is resampled.
                    raise SceneError(
                        f"{fname}:{space.name} ({entry.key}) fits only {placed} of the {wanted} foods "
                        "asked (scene.foods_per_fridge)"
                    )
            if scene.foods_per_fridge[1] > 0:
                break  # one compartment per fridge holds food; others stay free destinations

    def sample(self) -> SceneSpec:
        cfg, scene = self.config, self.config.scene
        tables, fridges, foods = (
            self.pool(cfg.assets.tables, "table"),
            self.pool(cfg.assets.fridges, "fridge"),
            self.pool(cfg.assets.foods, cfg.assets.movable),
        )
        self.foods = foods
        x = 0.0
        table_tops: list[TableTop] = []
        for _ in range(scene.tables):
            entry = self.pick(tables)
            geometry = entry_geometry(entry)
            top = geometry.surfaces[0]
            cx = x - geometry.bounds.lo[0]
            x = cx + geometry.bounds.hi[0] + TABLE_GAP
            name = self.name("table")
            self.objects.append(
                ObjectSpec(name, "table", self.ref(entry, cfg.assets.tables), Pose.from_xyz_yaw(cx, 0.0, 0.0, 0.0))
            )
            shift = np.array([cx, 0.0])
            table_tops.append((name, np.array(top.lo) + shift, np.array(top.hi) + shift, top.z, []))
        minis, fulls = _by_class(fridges, "mini"), _by_class(fridges, "full")
        if scene.fridge_tables and not minis:
            raise ConfigError(
                "scene.fridge_tables puts fridges on tables, but the fridge pool holds only full-size fridges "
                f"({', '.join(e.key for e in fulls)}): those stand on the floor (scene.floor_fridges)"
            )
        if scene.floor_fridges and not fulls:
            raise ConfigError(
                "scene.floor_fridges stands fridges on the floor, but the fridge pool holds only mini fridges "
                f"({', '.join(e.key for e in minis[:6])}): those stand on tables (scene.fridge_tables)"
            )
        for t in scene.fridge_tables:
            tname, tlo, thi, tz, blocked = table_tops[t - 1]
            entry = self.pick(minis)
            g = entry_geometry(entry)
            yaw = _facing_robot(g)
            flo, fhi = _footprint(g, 0.0, 0.0, yaw)
            y = thi[1] - 0.03 - fhi[1]
            x_lo, x_hi = tlo[0] + 0.03 - flo[0], thi[0] - 0.03 - fhi[0]
            if x_lo > x_hi:
                raise SceneError(f"fridge {entry.key} does not fit on {tname}")
            fx = float(self.rng.uniform(x_lo, x_hi))
            self.fridge(entry, Pose.from_xyz_yaw(fx, y, tz - g.bounds.lo[2] + 0.001, yaw), tname)
            blocked.append(_footprint(g, fx, y, yaw))
        back = max(t[2][1] for t in table_tops)
        for _ in range(scene.floor_fridges):
            # Full-size fridges stand on the floor at the end of the table row, backs in line with the tables'.
            entry = self.pick(fulls)
            g = entry_geometry(entry)
            yaw = _facing_robot(g)
            flo, fhi = _footprint(g, 0.0, 0.0, yaw)
            fx, fy = x - flo[0], back - fhi[1]
            x = fx + fhi[0] + TABLE_GAP
            self.fridge(entry, Pose.from_xyz_yaw(fx, fy, 0.001 - g.bounds.lo[2], yaw), None)
            self.stations.append(_footprint(g, fx, fy, yaw))
        for tname, tlo, thi, tz, blocked in table_tops:
            # Food on a table goes in front of (or beside) its fridge: the free part of the top.
            n = int(self.rng.integers(scene.foods_per_table[0], scene.foods_per_table[1] + 1))
            for placed in range(n):
                free = _free_rects(tlo, thi, blocked)
                if not any(self.place_food(foods, tname, lo, hi, tz, (np.zeros(2), 0.0), 1.0) for lo, hi in free):
                    raise SceneError(f"{tname} fits only {placed} of the {n} foods asked (scene.foods_per_table)")
        goal = self.goal()
        robot, camera = self.robot(table_tops), self.camera(table_tops)
        return SceneSpec(cfg.task, 0, tuple(self.objects), robot, goal, camera)

    def goal(self) -> GoalSpec:
        g = self.config.goal
        foods = [o for o in self.objects if o.kind == "food"]
        starts = [o for o in foods if (o.support or "").startswith("fridge") == (g.start == "fridge")]
        if not starts:
            raise SceneError(f"no food starts in a {g.start}")
        # Only problems a Fetch could solve: food where its hand can take it, into a space it fits and the
        # hand can set it down in (`FETCH.hand_room`), behind a door that is open or that it can pull.
        starts = [o for o in starts if self._reachable(o.support or "")] if g.start == "fridge" else starts
        if not starts:
            raise SceneError("no food where the hand can take it")
        obj = starts[int(self.rng.integers(len(starts)))]
        if g.kind == "holding":
            return GoalSpec("holding", obj.name)
        if g.kind == "on":
            tables = [o.name for o in self.objects if o.kind == "table" and o.name != obj.support]
            return GoalSpec("on", obj.name, tables[int(self.rng.integers(len(tables)))])
        here = (obj.support or "").split(":")[0]
        spaces = []
        for o in self.objects:
            if o.kind != "fridge":
                continue
            if g.target == "other_fridge" and o.name == here:
                continue
            size = (object_geometry(obj).rest_bounds or object_geometry(obj).bounds).size
            for space in object_geometry(o).spaces:
                name = f"{o.name}:{space.name}"
                room = space.holds(size) and self._reachable(name)
                if room and name != obj.support and (g.target != "same_fridge" or o.name == here):
                    spaces.append(name)
        if not spaces:
            raise SceneError("no destination space for the goal")
        return GoalSpec("in", obj.name, spaces[int(self.rng.integers(len(spaces)))])

    def _reachable(self, region: str) -> bool:
        """Whether the hand can reach into a fridge space: room for it, and a door in front that has a
        handle it can pull (`assets/handles.py`) or stands open out of the way (`OUT_OF_THE_WAY`)."""
        fridge = next(o for o in self.objects if o.name == region.split(":")[0])
        space = self._space_of(region)
        angles = dict(fridge.doors)
        doors = [d for d in object_geometry(fridge).doors if d.name in space.doors]
        way_in = any(
            d.handle_part or abs(angles.get(d.name, d.closed) - d.closed) >= OUT_OF_THE_WAY - 1e-9 for d in doors
        )
        return space.reach_height >= FETCH.hand_room and way_in

    def _space_of(self, support: str | None) -> Space:
        fridge, name = (support or "").split(":")
        owner = next(o for o in self.objects if o.name == fridge)
        return next(s for s in object_geometry(owner).spaces if s.name == name)

    def _row(self, tops: list[TableTop]) -> tuple[float, float, float]:
        """The row of tables and floor fridges: its x extent and its front edge's y."""
        los = [t[1] for t in tops] + [r[0] for r in self.stations]
        his = [t[2] for t in tops] + [r[1] for r in self.stations]
        return min(lo[0] for lo in los), max(hi[0] for hi in his), min(lo[1] for lo in los)

    def robot(self, tops: list[TableTop]) -> RobotSpec:
        row_lo, row_hi, front = self._row(tops)
        x_lo, x_hi = row_lo + 0.2, row_hi - 0.2
        x = float(self.rng.uniform(x_lo, x_hi))
        y = front - float(self.rng.uniform(*self.config.scene.robot_distance))
        yaw = math.pi / 2 + float(self.rng.uniform(-0.4, 0.4))
        tucked = FETCH.keyframe("tucked").values(FETCH.group("arm"))
        return RobotSpec((x, y, yaw), float(self.rng.uniform(0.0, 0.3)), tucked)

    def camera(self, tops: list[TableTop]) -> CameraSpec:
        c = self.config.camera
        row_lo, row_hi, _ = self._row(tops)
        cx = (row_lo + row_hi) / 2
        target = np.array([cx, 0.0, c.target_height])
        offset = np.array([c.eye_offset[0], c.eye_offset[1], c.eye_offset[2] - c.target_height])
        # Tables and fridges whole in the picture (a full-size fridge on the floor included): the camera
        # backs off along its line of sight as far as they need.
        corners = []
        for o in self.objects:
            if o.kind in ("table", "fridge"):
                g = object_geometry(o)
                lo, hi = np.array(g.bounds.lo), np.array(g.bounds.hi)
                angles = dict(o.doors)
                points = [
                    box_corners(lo, hi),
                    *(door_edge(d, angles[d.name], lo, hi, np.array(g.front)) for d in g.doors),
                ]
                corners.append(to_world(np.concatenate(points), np.array(o.pose.p), o.pose.yaw))
        eye = framed_eye(np.concatenate(corners), offset, target, c.fovy_deg, c.width / c.height)
        return CameraSpec(
            (float(eye[0]), float(eye[1]), float(eye[2])),
            (cx, 0.0, c.target_height),
            c.width,
            c.height,
            c.fovy_deg,
            c.crop_size,
        )


def _facing_robot(geometry: ModelGeometry) -> float:
    """The yaw that turns a fridge's front towards -y, where the robot stands."""
    assert geometry.front is not None
    return math.atan2(-1.0, 0.0) - math.atan2(geometry.front[1], geometry.front[0])


def _by_class(fridges: list[CatalogEntry], fridge_class: str) -> list[CatalogEntry]:
    return [e for e in fridges if entry_geometry(e).fridge_class == fridge_class]


def _front_part(lo: np.ndarray, hi: np.ndarray, front: tuple[float, float, float] | None, keep: float) -> Rect:
    """The part of a floor rectangle (model frame) nearest the fridge's front, `keep` of its depth."""
    if front is None:
        return lo, hi
    axis = int(np.argmax(np.abs(front[:2])))
    depth = hi[axis] - lo[axis]
    lo, hi = lo.copy(), hi.copy()
    if front[axis] > 0:
        lo[axis] = hi[axis] - keep * depth
    else:
        hi[axis] = lo[axis] + keep * depth
    return lo, hi


def _free_rects(lo: np.ndarray, hi: np.ndarray, blocked: list[Rect]) -> list[Rect]:
    """Parts of a table top rectangle left free by the fridge footprints (left, right and front strips)."""
    rects = [(lo, hi)] if not blocked else []
    for blo, bhi in blocked:
        rects += [
            (lo, np.array([blo[0] - 0.02, hi[1]])),
            (np.array([bhi[0] + 0.02, lo[1]]), hi),
            (lo, np.array([hi[0], blo[1] - 0.02])),
        ]
    return [(a, b) for a, b in rects if np.all(b - a > 0.1)]


def object_geometry(obj: ObjectSpec) -> ModelGeometry:
    """The derived geometry of the model an object spec names."""
    return entry_geometry(find_entry(resolve_root(obj.model.root), obj.model.key))


def sample_spec(config: TaskConfig, seed: int, attempt: int = 0) -> SceneSpec:
    """One candidate spec; raises SceneError when this attempt cannot satisfy the task's layout."""
    spec = _Sampler(config, seed, attempt).sample()
    return SceneSpec(spec.task, seed, spec.objects, spec.robot, spec.goal, spec.camera, attempt)


def layout_spec(
    config: TaskConfig, seed: int, first_attempt: int = 0, rejections: list[str] | None = None
) -> SceneSpec:
    """The first attempt (from `first_attempt`) whose layout is valid, without physics; `realise` adds the
    physics check. Raises PigiError, naming the last reason, when `scene.max_attempts` run out."""
    rejections = [] if rejections is None else rejections
    for attempt in range(first_attempt, config.scene.max_attempts):
        try:
            return sample_spec(config, seed, attempt)
        except SceneError as exc:
            rejections.append(f"attempt {attempt}: layout: {exc}")
    last = rejections[-1] if rejections else "none left"
    raise PigiError(f"seed {seed}: no valid scene in {config.scene.max_attempts} attempts; last: {last}")
