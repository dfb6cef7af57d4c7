"""Predicate and action names rephrased into plain English for the pretrained text encoder.

The paper rewrites names such as `isjointto` and `pull-open` into "this is a joint of that object" and
"pull the handle of door joint", because a sentence encoder knows sentences, not identifiers. Every name
of the kitchen domain has a phrase here (a test checks that none is missing); the one-hot text ablation
uses the same vocabulary, in this order.
"""

from pigi_sapien.domain.kitchen import ACTIONS, PREDICATES

PHRASES: dict[str, str] = {
    # actions
    "move": "drive the robot base to a new configuration",
    "pull_open": "pull the handle of a door joint to open it",
    "pick": "pick up the object from where it rests",
    "place": "place the held object down in a region",
    # static types and relations
    "Food": "this is a food item",
    "Graspable": "this object can be grasped",
    "Table": "this is a table surface",
    "Space": "this is a storage space inside a fridge",
    "Fridge": "this is a fridge",
    "Door": "this is a door",
    "HasHandle": "this door has a handle to pull",
    "IsJoint": "this is a joint of that object",
    "IsSpaceOf": "this is a space inside that object",
    "Containable": "this object fits inside that space",
    "Stackable": "this object can stand on that surface",
    "Pose": "this is a pose of the object",
    "Position": "this is a position of the door joint",
    "BConf": "this is a configuration of the robot base",
    "IsClosedPosition": "this door position is closed",
    # fluents
    "Supported": "the object at this pose is supported by that region",
    "AtPose": "the object is at this pose",
    "In": "the object is inside that space",
    "On": "the object is on that surface",
    "Holding": "the robot is holding the object",
    "AtGrasp": "the robot holds the object with this grasp",
    "HandEmpty": "the robot hand is empty",
    "AtPosition": "the door joint is at this position",
    "Closed": "the door is closed",
    "Open": "the door is open",
    "Pulled": "the door has been pulled",
    "AtBConf": "the robot base is at this configuration",
    "CanMove": "the robot can move",
}

# One fixed order: the one-hot ablation's indices and the rows of a checkpoint's text features.
VOCABULARY: tuple[str, ...] = tuple(sorted(set(ACTIONS) | set(PREDICATES)))


def phrase(name: str) -> str:
    return PHRASES[name]


def word_index(name: str) -> int:
    return VOCABULARY.index(name)
