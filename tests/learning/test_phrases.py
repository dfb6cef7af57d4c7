from pigi_sapien.domain.kitchen import ACTIONS, PREDICATES
from pigi_sapien.learning.phrases import PHRASES, VOCABULARY


def test_every_domain_name_has_a_distinct_plain_phrase() -> None:
    assert set(VOCABULARY) == set(ACTIONS) | set(PREDICATES) == set(PHRASES)
    assert len(set(PHRASES.values())) == len(PHRASES)
    assert all(" " in phrase and phrase == phrase.lower() for phrase in PHRASES.values())
