"""Cameras and pictures: RGB, per-entity segmentation, and projecting points into the image."""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sapien

from pigi_sapien.world.builder import BuiltScene
from pigi_sapien.world.framing import camera_axes
from pigi_sapien.world.spec import CameraSpec


def look_at(eye: np.ndarray, target: np.ndarray) -> sapien.Pose:
    """SAPIEN cameras look along +x with +z up."""
    forward, left, up = camera_axes(eye, target)
    m = np.eye(4)
    m[:3, :3] = np.stack([forward, left, up], axis=1)
    m[:3, 3] = eye
    return sapien.Pose(m)


@dataclass
class Picture:
    rgb: np.ndarray  # H x W x 3 uint8
    segmentation: np.ndarray  # H x W int: entity per_scene_id (0 = background)
    intrinsic: np.ndarray  # 3 x 3
    extrinsic: np.ndarray  # 3 x 4, world -> camera (OpenCV convention)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (u, v) of world points; points behind the camera get NaN."""
        cam = (self.extrinsic[:, :3] @ points.T).T + self.extrinsic[:, 3]
        uvw = (self.intrinsic @ cam.T).T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = uvw[:, :2] / uvw[:, 2:3]
        uv[cam[:, 2] <= 1e-6] = np.nan
        return uv


def add_camera(built: BuiltScene, spec: CameraSpec) -> sapien.render.RenderCameraComponent:
    camera = built.scene.add_camera("scene_camera", spec.width, spec.height, np.deg2rad(spec.fovy_deg), 0.05, 20.0)
    camera.entity.set_pose(look_at(np.array(spec.eye), np.array(spec.target)))
    skip_brdf_table(built.scene, camera)
    return camera


def skip_brdf_table(scene: sapien.Scene, camera: sapien.render.RenderCameraComponent) -> None:
    """Spare the process SAPIEN's BRDF lookup table.

    On a camera's first picture in a process, SAPIEN computes a 512 x 512 BRDF table (a compute pass of
    1024 samples a texel: 3-8 s on lavapipe, most of the renderer's start-up) unless the camera is given
    one. The shader reads it only to weigh the environment map's specular reflection, and the scenes here
    have no environment map (its default is black; they are lit by ambient, directional and point lights),
    so no value of the table reaches a pixel: the pictures equal those with SAPIEN's own table, checked in
    tests/world/test_camera.py. A scene that sets an environment map keeps SAPIEN's table."""
    if scene.render_system.get_cubemap() is not None:
        return
    camera.set_texture("BRDFLUT", _zero_table())


@lru_cache(maxsize=1)
def _zero_table() -> sapien.render.RenderTexture:
    return sapien.render.RenderTexture(np.zeros((4, 4, 4), np.float32), 2, "R32G32B32A32Sfloat")


def take_picture(built: BuiltScene, camera: sapien.render.RenderCameraComponent) -> Picture:
    built.scene.update_render()
    camera.take_picture()
    color = np.asarray(camera.get_picture("Color"))
    if color.dtype != np.uint8:
        color = (np.clip(color, 0, 1) * 255).astype(np.uint8)
    seg = np.asarray(camera.get_picture("PositionSegmentation"))[..., 3].astype(np.int64)
    return Picture(
        color[..., :3].copy(), seg, np.asarray(camera.get_intrinsic_matrix()), np.asarray(camera.get_extrinsic_matrix())
    )
