"""The 3D engine: camera, object poses, normals and lights, VUE playback, and the pipeline
that turns a scene at a frame into raster calls (numpy; the pixels are ``demokit.raster``'s).

The pieces effects use:

* :class:`SceneDrawer` — a whole ASC scene (+ VUE animation) drawn at any frame.
* :func:`draw_posed_mesh` — one mesh with a :class:`Pose` and a :class:`Camera`.
* :func:`build_materials` — palette, shade table and textures for some material names.
"""

from demokit.engine.camera import Camera, Frustum, pixel_aspect_for
from demokit.engine.lighting import LightSet
from demokit.engine.materials import Look, Materials
from demokit.engine.materials import build as build_materials
from demokit.engine.pipeline import PreparedMesh, View, draw_object
from demokit.engine.playback import Playback, SceneState
from demokit.engine.scene_drawer import SceneDrawer, auto_camera, draw_posed_mesh
from demokit.engine.transform import Pose

__all__ = [
    "Camera",
    "Frustum",
    "LightSet",
    "Look",
    "Materials",
    "Playback",
    "Pose",
    "PreparedMesh",
    "SceneDrawer",
    "SceneState",
    "View",
    "auto_camera",
    "build_materials",
    "draw_object",
    "pixel_aspect_for",
    "draw_posed_mesh",
]
