"""User-facing errors. The CLI prints their message on one line and exits with their code."""


class PigiError(Exception):
    """An error caused by input the user can fix (exit code 2)."""

    exit_code = 2


class ConfigError(PigiError):
    """A task or run configuration is malformed; the message names the field."""


class AssetError(PigiError):
    """A model directory, URDF or mesh is missing or broken."""


class SceneError(Exception):
    """A scene spec could not be realised physically (objects fall, sink or interpenetrate)."""


class RenderError(PigiError):
    """No Vulkan device could render; the message says how to install one."""

    exit_code = 1
