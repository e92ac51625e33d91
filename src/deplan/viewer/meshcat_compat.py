"""meshcat (and Pinocchio's meshcat visualizer), imported once with a foreign warning silenced.

meshcat 0.3.2 imports ``zmq.eventloop.ioloop``, deprecated since pyzmq 17: not ours to
fix, so the viewer's modules import meshcat from here rather than directly.
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    from meshcat.animation import Animation
    from pinocchio.visualize import MeshcatVisualizer
    from pinocchio.visualize.meshcat_visualizer import DaeMeshGeometry

__all__ = ["Animation", "DaeMeshGeometry", "MeshcatVisualizer", "meshcat", "mg"]
