"""`pigi assets check`'s verdicts, from the models' files and collision pieces."""

import pytest

from pigi_sapien.motion.model_check import check_model, format_report
from tests.assets.test_spaces import REAL_FRIDGES, fridge_entry


def test_a_generated_fridge_is_plannable() -> None:
    report = check_model(fridge_entry("Fridge/fridge_04"))
    assert report.plannable and len(report.doors) == 2 and all(d.pullable for d in report.doors)
    assert all(s.free == 1.0 for s in report.spaces)


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_every_shared_fridge_gets_a_verdict(key: str) -> None:
    report = check_model(fridge_entry(key))
    text = format_report(report)
    assert text.startswith(key) and report.verdict in text
    if not report.plannable:
        # Only a fridge none of whose doors the hand can pull (MiniFridge/11709: glass doors, nothing on them).
        assert report.verdict.startswith("no door the hand can pull open")
