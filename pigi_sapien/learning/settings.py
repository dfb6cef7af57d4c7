"""PIGINet's settings: what the model sees (the ablation switches of the paper's Figure 5) and how it
trains. Frozen, so a checkpoint records exactly the settings it was trained with."""

from dataclasses import asdict, dataclass, fields
from typing import Any, Literal, get_args

from pigi_sapien.errors import ConfigError

ObjectEmbedding = Literal["image", "name", "both"]
ValueMode = Literal["all", "none", "no_poses", "no_angles"]
TextMode = Literal["pretrained", "onehot"]
Readout = Literal["first", "last_action"]

# Initial literals that say nothing a token does not already carry: the type of an object (its crop and
# its relations show it), `Pose`/`Position`/`BConf` (the initial `AtPose`/`AtPosition`/`AtBConf` name the
# same values), `Supported` (`AtPose` with `In`/`On`), and `Containable`/`Stackable` (every food fits every
# region in these tasks). Dropping them leaves ~30 initial tokens on the two-fridge problems instead of
# ~100.
# `IsJoint`/`IsSpaceOf` name a door's and a compartment's fridge, which the parent embedding (`parents`)
# carries: they are left out only while it does (`ModelSettings.dropped_init`). On two_fridge_in they were
# 9 of the ~26 initial tokens, and with a plan of 8 actions the cut to 32 tokens lost ~3 others at random;
# without the two, little is cut.
PARENT_PREDICATES = ("IsJoint", "IsSpaceOf")
DROPPED_PREDICATES = (
    "BConf",
    "Containable",
    "Door",
    "Food",
    "Fridge",
    "Graspable",
    "IsJoint",
    "IsSpaceOf",
    "Pose",
    "Position",
    "Space",
    "Stackable",
    "Supported",
    "Table",
)


@dataclass(frozen=True)
class ModelSettings:
    width: int = 128  # every embedding and the Transformer's model width
    layers: int = 3
    heads: int = 4
    feedforward: int = 256
    dropout: float = 0.1
    max_tokens: int = 32  # plan and goal are kept whole; initial tokens are shuffled, then cut to fit
    objects: ObjectEmbedding = "both"  # crop features, a random identity embedding per object, or both
    values: ValueMode = "all"
    text: TextMode = "pretrained"
    init: bool = True  # whether initial-state tokens are in the sequence at all
    dropped_predicates: tuple[str, ...] = DROPPED_PREDICATES
    identities: int = 64  # size of the identity table for `objects: name|both` (objects per problem at most)
    # Which output position is read: the paper's first position (the first action, always `move`, which
    # sees the later actions only through the goal and initial tokens), or the last action's, which the
    # causal mask lets see the whole plan. On two_fridge_pick (training/README.md) the paper's set-up
    # (first position, no places, no parents) reached validation AUROC 0.59 after 2 epochs and 0.92 after
    # 12; this one 0.86 after 2 and 0.92 after 9.
    readout: Readout = "last_action"
    # With crop features (`objects: image|both`): add where the crop sits in the scene picture, so that a
    # door and the compartment behind it can be matched by place (a crop alone has lost it).
    places: bool = True
    # With identities (`objects: name|both`): a part's embedding (a door, a compartment) also carries its
    # parent's identity (its fridge), which `IsJoint`/`IsSpaceOf` state anyway, so parts of one fridge match.
    parents: bool = True
    # A second output: the log of the binder samples refining a skeleton draws (bound, refuted or out of
    # budget; remembered prefixes counted, so a cost from scratch), trained on the datasets' labels, so that
    # the planner can order by probability over cost. (Recorded seconds were tried first: labelled in
    # Baseline's order with shared prefixes remembered, they made long skeletons look cheap.)
    # Checkpoints saved before it have none (`checkpoint.load_checkpoint`).
    cost_head: bool = True

    def dropped_init(self) -> frozenset[str]:
        """Initial predicates left out of the sequence: `dropped_predicates`, but `PARENT_PREDICATES` only
        where a parent embedding states what they state (`parents` with identities)."""
        carried = self.parents and self.objects in ("name", "both")
        return frozenset(p for p in self.dropped_predicates if carried or p not in PARENT_PREDICATES)

    def __post_init__(self) -> None:
        _check_choice("objects", self.objects, ObjectEmbedding)
        _check_choice("values", self.values, ValueMode)
        _check_choice("text", self.text, TextMode)
        _check_choice("readout", self.readout, Readout)
        if self.width % self.heads:
            raise ConfigError(f"model.width ({self.width}) must be a multiple of model.heads ({self.heads})")
        for name in ("width", "layers", "heads", "feedforward", "max_tokens", "identities"):
            if getattr(self, name) < 1:
                raise ConfigError(f"model.{name} must be at least 1")
        if not 0 <= self.dropout < 1:
            raise ConfigError("model.dropout must be in [0, 1)")

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["dropped_predicates"] = list(self.dropped_predicates)
        return data

    @staticmethod
    def from_json(data: dict[str, Any]) -> "ModelSettings":
        known = {f.name for f in fields(ModelSettings)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"model: unknown setting {unknown[0]!r}")
        values = dict(data)
        if "dropped_predicates" in values:
            values["dropped_predicates"] = tuple(values["dropped_predicates"])
        return ModelSettings(**values)


@dataclass(frozen=True)
class TrainSettings:
    epochs: int = 30
    batch: int = 64
    learning_rate: float = 3e-4
    weight_decay: float = 0.01
    patience: int = 5  # epochs without a better validation AUROC before stopping
    seed: int = 0
    validation: float = 0.1  # share of problems (never of skeletons) held out
    views: int = 4  # crop views cached per object: the original and views-1 augmented ones
    threads: int = 2  # torch CPU threads: results are deterministic for a seed and a thread count
    # Whether the 0 labels that may be wrong (refinement gave up for budget, hit the time cap, or never ran:
    # `train.DOUBTFUL`) are trained on. Validation reports every label either way.
    # Leaving them out raised two_fridge_in's validation AUROC from 0.940 to 0.949 on all labels, 0.963 to
    # 0.968 on the certain ones (training/README.md).
    # Since the cost head: true. A skeleton refinement gives up on within the sample budget is, to a planner
    # with that budget, one that fails, and the most expensive kind (92% of PIGI's false-positive time in the
    # replay of the test sets, issue 31): a model that never saw them scored them near 1.
    train_on_doubtful: bool = True
    # The cost head's loss weight: BCE + cost_weight * squared error of the log cost (`cost_head`).
    cost_weight: float = 0.25

    def __post_init__(self) -> None:
        for name in ("epochs", "batch", "patience", "views", "threads"):
            if getattr(self, name) < 1:
                raise ConfigError(f"training.{name} must be at least 1")
        if self.learning_rate <= 0 or self.weight_decay < 0:
            raise ConfigError("training.learning_rate must be positive and training.weight_decay not negative")
        if self.cost_weight < 0:
            raise ConfigError("training.cost_weight must not be negative")
        if not 0 <= self.validation <= 0.5:
            raise ConfigError("training.validation must be in [0, 0.5]")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _check_choice(name: str, value: str, choices: Any) -> None:
    if value not in get_args(choices):
        raise ConfigError(f"model.{name}: {value!r} is not one of {', '.join(get_args(choices))}")
