"""Finding the preset YAML files, installed or in the source tree."""
from __future__ import annotations

import os
import sys
from pathlib import Path

PACKAGE = "lmt_ros"


def config_dirs() -> list[Path]:
    """Where presets may live: the ament share dir, the prefix share dir, the source tree."""
    dirs = []
    try:  # a colcon / ROS install
        from ament_index_python.packages import get_package_share_directory

        dirs.append(Path(get_package_share_directory(PACKAGE)) / "config")
    except Exception:
        pass
    for prefix in (sys.prefix, os.environ.get("VIRTUAL_ENV", "")):
        if prefix:
            dirs.append(Path(prefix) / "share" / PACKAGE / "config")
    dirs.append(Path(__file__).resolve().parent.parent / "config")
    seen, out = set(), []
    for d in dirs:
        if d not in seen and d.is_dir():
            seen.add(d)
            out.append(d)
    return out


def preset_path(name: str = "default") -> Path:
    """Path of preset ``name`` (``default``, ``h34`` ... or a path to a YAML file)."""
    p = Path(name)
    if p.suffix in (".yaml", ".yml") and p.is_file():
        return p
    for d in config_dirs():
        candidate = d / (name if name.endswith((".yaml", ".yml")) else name + ".yaml")
        if candidate.is_file():
            return candidate
    known = sorted({f.stem for d in config_dirs() for f in d.glob("*.yaml")})
    raise ValueError(f"preset: {name!r} not found; known presets: {', '.join(known) or 'none'}")
