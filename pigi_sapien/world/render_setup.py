"""Renderer set-up: pick a Vulkan device (an NVIDIA GPU when present, else Mesa's lavapipe on the CPU).

SAPIEN pays a 3-4 s renderer start-up whenever every Scene has been freed, so one tiny Scene is kept
alive per process (`keep_renderer_alive`).
"""

import os
from pathlib import Path

from pigi_sapien.errors import RenderError

LAVAPIPE_ICD = Path("/usr/share/vulkan/icd.d/lvp_icd.json")
_keepalive: list[object] = []


def configure_vulkan() -> None:
    """Use lavapipe when no NVIDIA driver is installed and the user has not chosen an ICD."""
    has_nvidia = Path("/proc/driver/nvidia").exists()
    if not has_nvidia and "VK_ICD_FILENAMES" not in os.environ and LAVAPIPE_ICD.is_file():
        os.environ["VK_ICD_FILENAMES"] = str(LAVAPIPE_ICD)


def init_renderer() -> None:
    configure_vulkan()
    import sapien

    if _keepalive:
        return
    try:
        sapien.render.set_camera_shader_dir("minimal")
        sapien.render.set_picture_format("Color", "r8g8b8a8unorm")
        sapien.render.set_picture_format("ColorRaw", "r8g8b8a8unorm")
        sapien.render.set_picture_format("PositionSegmentation", "r16g16b16a16sint")
        _keepalive.append(sapien.Scene())
    except RuntimeError as exc:
        raise RenderError(
            f"no Vulkan device can render ({exc}); run `make setup` (installs Mesa's lavapipe on Debian) "
            "or install a GPU driver"
        ) from None


def render_device() -> "sapien.Device":  # type: ignore[name-defined]  # noqa: F821
    """The device this process renders on: SAPIEN renders on one device per process, so a scene made by
    another library (mani-skill's) must use this one."""
    init_renderer()
    return _keepalive[0].render_system.device  # type: ignore[attr-defined]
