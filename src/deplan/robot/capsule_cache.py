"""On-disk cache of fitted capsules.

Fitting reads every mesh of a robot and runs a small optimisation per link;
the result depends only on the URDF, the meshes and the fitting code, so it
is stored under a hash of those.  The folder is ``$DEPLAN_CACHE_DIR``, else
``$XDG_CACHE_HOME/deplan``, else ``~/.cache/deplan``; a folder that cannot be
written only costs a warning and a refit next time.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path

import numpy as np

from deplan.robot.model import CapsuleSpec

log = logging.getLogger(__name__)

#: Bump when the fitting or the stored format changes: old entries are then ignored.
VERSION = 1


def cache_dir() -> Path:
    if os.environ.get("DEPLAN_CACHE_DIR"):
        return Path(os.environ["DEPLAN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "deplan"


def key(urdf: Path, meshes: list, collision_model: str = "single") -> str:
    """A hash of the fitting version, the collision model (``single`` adds nothing, so
    its entries from before the models keep their key), the URDF's bytes and every mesh's
    bytes (or name)."""
    tag = "" if collision_model == "single" else f"/{collision_model}"
    digest = hashlib.sha256(f"deplan-capsules/{VERSION}{tag}".encode())
    digest.update(urdf.read_bytes())
    for mesh in meshes:
        digest.update(b"\0")
        if isinstance(mesh, Path):
            digest.update(mesh.read_bytes())
        else:
            digest.update(str(mesh).encode())
    return digest.hexdigest()


def _path(digest: str) -> Path:
    return cache_dir() / "capsules" / f"{digest}.json"


def load(digest: str):
    """``(specs, bare_links)`` stored under ``digest``, or None."""

    path = _path(digest)
    try:
        doc = json.loads(path.read_text())
        specs = [
            CapsuleSpec(
                c["link"], np.array(c["a"]), np.array(c["b"]), float(c["radius"]), c["source"]
            )
            for c in doc["capsules"]
        ]
        return specs, list(doc["bare_links"])
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        log.warning("ignoring unreadable capsule cache %s: %s", path, exc)
        return None


def store(digest: str, specs, bare_links) -> None:
    path = _path(digest)
    doc = {
        "version": VERSION,
        "capsules": [
            {
                "link": s.link,
                "a": np.asarray(s.a).tolist(),
                "b": np.asarray(s.b).tolist(),
                "radius": s.radius,
                "source": s.source,
            }
            for s in specs
        ],
        "bare_links": list(bare_links),
    }
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(doc))
        tmp.replace(path)
    except OSError as exc:
        log.warning("could not write the capsule cache %s: %s", path, exc)
