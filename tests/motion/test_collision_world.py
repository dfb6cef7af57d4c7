"""The box-culled checker against mplib's own full check, and the hand and body checks against the
whole robot's, on random configurations in a generated kitchen and in one of real fridges (hundreds of
hollow-body pieces)."""

from pathlib import Path

import numpy as np
import pytest
import sapien

from pigi_sapien.config.task import load_task
from pigi_sapien.motion.collision_world import CheckLog, CollisionWorld
from pigi_sapien.motion.samplers import object_box
from pigi_sapien.motion.shapes import collide
from pigi_sapien.paths import shared_partnet_dir
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.realise import realise


@pytest.fixture(scope="module", params=["two_fridge_in", "two_fridge_in_real"])
def world(request: pytest.FixtureRequest) -> CollisionWorld:
    if request.param.endswith("_real") and shared_partnet_dir() is None:
        pytest.skip("../shared/partnet_mobility is not present")
    return CollisionWorld(realise(load_task(Path(f"tasks/{request.param}.yaml")), 0).built)


def _configurations(world: CollisionWorld, n: int, seed: int = 0) -> list[np.ndarray]:
    """Random configurations around the start, the base wandering among tables and fridges."""
    rng = np.random.default_rng(seed)
    limits = world.planner.joint_limits
    group = np.asarray(world.planner.move_group_joint_indices)
    start = world.from_sapien(world.built.robot.get_qpos())
    out = []
    for _ in range(n):
        q = start.copy()
        q[group] += rng.normal(0.0, 0.6, len(group))
        out.append(np.clip(q, limits[:, 0], limits[:, 1]))
    return out


def _pairs(collisions: list) -> set[tuple[str, str]]:  # type: ignore[type-arg]
    return {(c.robot_link, c.obstacle) for c in collisions}


def test_culled_checks_find_exactly_what_mplib_finds(world: CollisionWorld) -> None:
    planning_world = world.planner.planning_world
    names = []
    for i, (obj, owner) in enumerate(zip(world.obstacles.objects, world.obstacles.owners, strict=True)):
        names.append(f"{owner}/{i}")
        planning_world.set_normal_object(names[-1], obj)
    try:
        colliding = 0
        for q in _configurations(world, 300):
            world.planner.robot.set_qpos(q, True)
            reference = set()
            for result in planning_world.collide_full():
                other = "self" if result.collision_type == "self" else result.object_name2.split("/")[0]
                reference.add((result.link_name1, other))
            assert _pairs(world.collisions(q)) == reference
            colliding += bool(reference)
        assert 30 <= colliding <= 270  # the sample exercises both answers
    finally:
        for name in names:
            planning_world.remove_normal_object(name)


def _every_pair_in_order(world: CollisionWorld, q: np.ndarray) -> list[tuple[str, str]]:
    """(link, obstacle) contacts from testing every self pair, then every robot shape against every obstacle,
    in the order they are listed, each kept at its first contact."""
    robot = world.robot
    robot.place(q)
    objects = robot.placed_objects()
    found: dict[tuple[str, str], None] = {}
    for i, j in robot.pairs.tolist():
        if collide(objects[i], objects[j]):
            found.setdefault((robot.links[i], "self"), None)
    for i, obj in enumerate(objects):
        for other, owner in zip(world.obstacles.objects, world.obstacles.owners, strict=True):
            if collide(obj, other):
                found.setdefault((robot.links[i], owner), None)
    return list(found)


def test_contacts_come_in_the_order_of_the_pairs_tested(world: CollisionWorld) -> None:
    """Binders report a failed straight line by its first contact, so the order is part of the answer."""
    several = 0
    for q in _configurations(world, 200, seed=4):
        found = [(c.robot_link, c.obstacle) for c in world.collisions(q)]
        assert found == _every_pair_in_order(world, q)
        several += len(found) > 1
    assert several > 5


def test_is_free_answers_as_collisions_and_logs_the_same_objects(world: CollisionWorld) -> None:
    food = next(n for n in world.built.actors)
    q0 = world.from_sapien(world.built.robot.get_qpos())
    answers = set()
    for held in (False, True):
        if held:  # the food held where it lies, so that it swings through the scene with the arm
            world.attach(food, world.built.actors[food].pose.inv() * world.end_effector_pose(q0))
        try:
            for q in _configurations(world, 150, seed=5):
                world.log = CheckLog()
                expected = not world.collisions(q)
                touched = world.log.touched
                world.log = CheckLog()
                assert world.is_free(q) == expected
                assert world.log.touched == touched
                answers.add((held, expected, bool(touched)))
        finally:
            world.detach()
    assert {(False, True, False), (False, False, True), (True, False, True)} <= answers


def test_hand_and_body_checks_match_the_whole_robot(world: CollisionWorld) -> None:
    hand_hits = body_hits = 0
    for q in _configurations(world, 300, seed=1):
        full = {(link, o) for link, o in _pairs(world.collisions(q)) if o != "self"}
        hand = _pairs(world.hand_collisions(world.end_effector_pose(q)))
        assert hand == {(link, o) for link, o in full if link in FETCH.hand_links}
        body = set(world.body_collisions(q))
        assert body == {o for link, o in full if link in FETCH.body_links}
        hand_hits += bool(hand)
        body_hits += bool(body)
    assert hand_hits > 5 and body_hits > 5


def test_held_food_is_checked_at_the_gripper(world: CollisionWorld) -> None:
    food = next(n for n in world.built.actors)
    q = world.from_sapien(world.built.robot.get_qpos())
    gripper = world.end_effector_pose(q)
    # Hold the food where it lies, rigidly, then put the gripper where that sinks it into a table top.
    world.attach(food, world.built.actors[food].pose.inv() * gripper)
    try:
        lo, hi = object_box(world.built, "table1")
        top = sapien.Pose([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] - 0.01])
        inside = top * (gripper.inv() * world.built.actors[food].pose).inv()
        assert "table1" in {c.obstacle for c in world.hand_collisions(inside) if c.robot_link == f"held:{food}"}
        assert not [c for c in world.hand_collisions(inside, held=False) if c.robot_link.startswith("held:")]
    finally:
        world.detach()


def test_the_log_gathers_every_object_a_check_met(world: CollisionWorld) -> None:
    world.log = CheckLog()
    met: set[str] = set()
    for q in _configurations(world, 100, seed=2):
        met |= {c.obstacle for c in world.collisions(q) if c.obstacle != "self"}
        met |= set(world.body_collisions(q))
    assert met and world.log.touched == met and not world.log.failed_moves


def test_a_door_synced_after_it_swings_is_where_a_fresh_checker_puts_it(world: CollisionWorld) -> None:
    """Syncing places again only entities that moved: the swung door's pieces follow it, the fridge's
    body keeps its placed pieces, and checks agree with a checker built from scratch."""
    fridge = world.built.articulations["fridge1"]
    q0 = fridge.get_qpos().copy()
    body = [o for o, owner in zip(world.obstacles.objects, world.obstacles.owners, strict=True) if owner == "fridge1"]
    door = [i for i, owner in enumerate(world.obstacles.owners) if owner.startswith("fridge1:")]
    shut = world.obstacles.centres[door].copy()
    limits = fridge.get_qlimits()
    swung = q0.copy()
    swung[0] = (limits[0][0] + limits[0][1]) / 2
    try:
        fridge.set_qpos(swung)
        world.sync_object("fridge1")
        fresh = CollisionWorld(world.built)
        for owner in set(fresh.obstacles.owners):
            mine = [i for i, o in enumerate(world.obstacles.owners) if o == owner]
            theirs = [i for i, o in enumerate(fresh.obstacles.owners) if o == owner]
            np.testing.assert_allclose(world.obstacles.centres[mine], fresh.obstacles.centres[theirs])
        after = [
            o for o, owner in zip(world.obstacles.objects, world.obstacles.owners, strict=True) if owner == "fridge1"
        ]
        assert all(a is b for a, b in zip(after, body, strict=True))
        door = [i for i, owner in enumerate(world.obstacles.owners) if owner.startswith("fridge1:")]
        assert np.abs(world.obstacles.centres[door] - shut).max() > 0.05  # the door did swing
        for q in _configurations(world, 100, seed=3):
            assert _pairs(world.collisions(q)) == _pairs(fresh.collisions(q))
    finally:
        fridge.set_qpos(q0)
        world.sync_object("fridge1")


def test_a_swung_door_meets_what_testing_every_pair_finds(world: CollisionWorld) -> None:
    """`object_collisions` culls by boxes; FCL on every pair of the door's pieces and the other objects'
    is the reference, over doors swung to random angles with a food item dropped where a door's piece is
    (a real fridge's door has ~60 pieces)."""
    rng = np.random.default_rng(4)
    fridges = {name: world.built.articulations[name] for name in ("fridge1", "fridge2")}
    saved = {name: art.get_qpos().copy() for name, art in fridges.items()}
    food = next(name for name, obj in world.built.actors.items() if world.built.spec.object(name).kind == "food")
    food_pose = world.built.actors[food].pose
    doors = [name for name in world.built.segments if ":door" in name]
    met = 0
    try:
        for _ in range(25):
            for name, art in fridges.items():
                limits = art.get_qlimits()
                art.set_qpos(rng.uniform(limits[:, 0], np.minimum(limits[:, 1], limits[:, 0] + 3.0)))
                world.sync_object(name)
            target = doors[rng.integers(len(doors))]
            pieces = [i for i, owner in enumerate(world.obstacles.owners) if owner == target]
            world.built.actors[food].set_pose(sapien.Pose(world.obstacles.centres[rng.choice(pieces)], food_pose.q))
            world.sync([food])
            for door in doors:
                family = door.split(":")[0]
                owned = zip(world.obstacles.objects, world.obstacles.owners, strict=True)
                mine = [o for o, owner in owned if owner == door]
                reference = {
                    owner
                    for other, owner in zip(world.obstacles.objects, world.obstacles.owners, strict=True)
                    if owner.split(":")[0] != family and any(collide(m, other) for m in mine)
                }
                assert world.object_collisions(door) == sorted(reference)
                met += bool(reference)
    finally:
        for name, art in fridges.items():
            art.set_qpos(saved[name])
            world.sync_object(name)
        world.built.actors[food].set_pose(food_pose)
        world.sync([food])
    assert met >= 10  # the dropped food is met, and other objects where doors swing into them
