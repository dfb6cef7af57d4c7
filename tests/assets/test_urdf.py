import math
from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.assets.urdf import parse_urdf, rpy_matrix
from pigi_sapien.errors import AssetError

URDF = """<robot name="r"><link name="base"/>
<link name="a"><visual><geometry><box size="1 2 3"/></geometry></visual></link>
<joint name="j" type="{type}"><origin xyz="1 0 0" rpy="0 0 1.5707963"/><axis xyz="0 0 1"/>
<parent link="base"/><child link="a"/><limit lower="-1" upper="2"/></joint></robot>"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "mobility.urdf"
    path.write_text(text)
    return path


def test_parse_and_forward_kinematics(tmp_path: Path) -> None:
    urdf = parse_urdf(_write(tmp_path, URDF.format(type="revolute")))
    assert urdf.root_link() == "base"
    joint = urdf.joints[0]
    assert (joint.lower, joint.upper) == (-1.0, 2.0)
    pose = urdf.link_poses({"j": math.pi / 2})["a"]
    assert np.allclose(pose[:3, 3], [1, 0, 0])
    assert np.allclose(pose[:3, :3] @ [1, 0, 0], [-1, 0, 0], atol=1e-6)
    assert urdf.links[1].visuals[0].kind == "box"


def test_continuous_joints_get_full_turn_limits(tmp_path: Path) -> None:
    urdf = parse_urdf(_write(tmp_path, URDF.format(type="continuous")))
    assert urdf.joints[0].upper == pytest.approx(math.pi)


def test_rpy_matches_urdf_convention() -> None:
    r = rpy_matrix((math.pi / 2, 0, -math.pi / 2))
    assert np.allclose(r @ [0, 1, 0], [0, 0, 1], atol=1e-9)  # a Y-up mesh becomes Z-up


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<robot><link name='a'>", "not valid XML"),
        ("<robo/>", "expected <robot>"),
        (URDF.format(type="hinge"), "unknown type"),
        (URDF.replace('<child link="a"/>', '<child link="zz"/>').format(type="fixed"), "missing link 'zz'"),
        ("<robot><link name='a'><visual><geometry><mesh/></geometry></visual></link></robot>", "without a filename"),
    ],
)
def test_broken_urdf_is_a_clear_error(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(AssetError, match=message):
        parse_urdf(_write(tmp_path, text))
