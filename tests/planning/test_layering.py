import subprocess
import sys

CODE = """
import sys
import pigi_sapien.domain.extract, pigi_sapien.domain.kitchen, pigi_sapien.domain.pddl
import pigi_sapien.planning.forbid_search
bad = sorted(m for m in ("sapien", "torch", "mani_skill", "mplib") if m in sys.modules)
print(",".join(bad))
"""


def test_domain_and_planning_import_no_simulator_or_torch() -> None:
    result = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
