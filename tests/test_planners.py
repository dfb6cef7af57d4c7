"""The one scorer factory: every planner of the registry by name, a split's learned planner on its base
task's model, and one-line errors for what cannot be built."""

from pathlib import Path

import pytest

from pigi_sapien.errors import PigiError
from pigi_sapien.learning.scorer import PigiScorer
from pigi_sapien.paths import CHECKPOINTS_DIR
from pigi_sapien.planners import create_scorer
from pigi_sapien.planning.registry import PLANNERS
from pigi_sapien.planning.scorers import BaselineScorer, OracleScorer

KNOWN = ((("move", "q0", "q1"),),)


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_registered_planner_builds(name: str) -> None:
    scorer = create_scorer(name, "two_fridge_in_real", oracle=KNOWN if name == "oracle" else None)
    expected = {"baseline": BaselineScorer, "oracle": OracleScorer}.get(name, PigiScorer)
    assert isinstance(scorer, expected)
    if isinstance(scorer, PigiScorer):  # the split's base task's model; PIGI-0/1 thresholds it
        assert scorer.checkpoint.tasks == {"two_fridge_in"}
        assert (scorer.accept is not None) == PLANNERS[name].binary


def test_what_cannot_be_built_is_one_line() -> None:
    with pytest.raises(PigiError, match="unknown planner 'fly'"):
        create_scorer("fly", "two_fridge_in")
    with pytest.raises(PigiError, match="needs the skeleton"):
        create_scorer("oracle", "two_fridge_in")
    with pytest.raises(PigiError, match="for the learned planners"):
        create_scorer("baseline", "two_fridge_in", Path(CHECKPOINTS_DIR / "all" / "piginet.pt"))
