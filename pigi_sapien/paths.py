"""Where the project's files live: the repository, its generated assets, caches and shared data."""

import os
from pathlib import Path

from pigi_sapien.errors import PigiError

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent
PARTNET_ASSETS_DIR = REPO_DIR / "partnet_assets"
TASKS_DIR = REPO_DIR / "tasks"
CHECKPOINTS_DIR = REPO_DIR / "checkpoints"
DATASETS_DIR = REPO_DIR / "datasets"
EVAL_DIR = REPO_DIR / "eval"


def cache_dir() -> Path:
    """Derived files (robot planning URDF, convex pieces): `$PIGI_CACHE_DIR`, else `~/.cache/pigi_sapien`."""
    env = os.environ.get("PIGI_CACHE_DIR")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "pigi_sapien"
    try:
        base.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PigiError(f"cannot use the cache folder {base} ({exc.strerror}); set PIGI_CACHE_DIR") from None
    return base


def shared_partnet_dir() -> Path | None:
    """Real PartNet-Mobility test models: `$PIGI_SHARED_PARTNET`, else `../shared/partnet_mobility`."""
    env = os.environ.get("PIGI_SHARED_PARTNET")
    candidate = Path(env) if env else REPO_DIR.parent / "shared" / "partnet_mobility"
    return candidate if candidate.is_dir() else None
