"""What the export and the server share: the scene's geometry from the project's configuration."""
from __future__ import annotations

import argparse
import os

from .scene import SceneGeometry, geometry_from_scene


def add_scene_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene-dir", default=None,
                   help="folder with meshes/walls.obj and meshes/box.obj for the room and the box "
                        "(default $TP_ROOT/config/scenes)")
    p.add_argument("--scene-rate", type=float, default=30.0,
                   help="frame transforms per second at most [Hz] (default 30)")
    p.add_argument("--remote-offset", default="0,0,0",
                   help="where the remote room W' lies in W, x,y,z [m] (default 0,0,0: overlaid)")
    p.add_argument("--no-scene", action="store_true", help="leave out /tf and /scene")


def geometry(args: argparse.Namespace) -> SceneGeometry:
    """SceneGeometry from the arguments; raises SystemExit naming a bad value."""
    scene_dir = args.scene_dir or os.path.join(os.environ.get("TP_ROOT", "."), "config", "scenes")
    g = geometry_from_scene(scene_dir)
    try:
        off = tuple(float(v) for v in args.remote_offset.split(","))
        if len(off) != 3:
            raise ValueError
    except ValueError:
        raise SystemExit(f"--remote-offset {args.remote_offset!r}: expected x,y,z in metres, "
                         "e.g. 6,0,0")
    g.remote_offset = off
    return g
