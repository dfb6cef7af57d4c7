import subprocess
import sys

CODE = """
import sys
import pigi_sapien.domain.extract, pigi_sapien.domain.kitchen, pigi_sapien.domain.pddl
import pigi_sapien.planning.forbid_search, pigi_sapien.planning.tamp, pigi_sapien.planning.registry
import pigi_sapien.eval.replay
bad = sorted(m for m in ("sapien", "torch", "mani_skill", "mplib") if m in sys.modules)
print(",".join(bad))
"""


def test_domain_planning_and_replay_import_no_simulator_or_torch() -> None:
    result = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""


LEARNING = """
import sys
import pigi_sapien.learning.model, pigi_sapien.learning.train, pigi_sapien.learning.scorer
bad = sorted(m for m in ("sapien", "mani_skill", "mplib", "pigi_sapien.planning.tamp", "pigi_sapien.world.builder")
             if m in sys.modules)
print(",".join(bad))
"""


def test_learning_imports_neither_the_simulator_nor_the_planning_loop() -> None:
    result = subprocess.run([sys.executable, "-c", LEARNING], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
