"""Point numba's on-disk cache at a directory keyed by the engine's own sources.

numba's ``cache=True`` checks only the source file of the function it caches:
a kernel that calls a changed function in another module would load stale
machine code.  Keying the cache directory by a hash of every lmt_core source
file makes any change to the engine recompile it once.  A user-set
``NUMBA_CACHE_DIR`` is left alone.  Must run before the kernels are decorated.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

KEEP = 3   # newest cache directories kept


def source_digest(package_dir: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(package_dir.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "lmt_ros" / "numba"
    target = base / source_digest(Path(__file__).resolve().parent)
    try:
        target.mkdir(parents=True, exist_ok=True)
        probe = target / ".writable"
        probe.touch()
    except OSError:
        return   # read-only home: numba's default (next to the sources)
    numba.config.CACHE_DIR = str(target)
    try:
        others = sorted((d for d in base.iterdir() if d.is_dir() and d != target),
                        key=lambda d: d.stat().st_mtime)
        for old in others[:-(KEEP - 1) or None]:
            shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass
