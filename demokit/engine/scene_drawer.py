"""The scene-level API: an ASC scene (and VUE animation) drawn at any frame.

>>> r = SceneDrawer(scene, vue, textures={"ASPHALT": tex}, shading="texture_gouraud")
>>> r.install_palette(fb); r.draw(fb, 120.5)

Effects that draw one mesh of their own use :func:`draw_posed_mesh` instead.
"""

from __future__ import annotations

import math

import numpy as np

from demokit.engine import lighting
from demokit.engine import materials as mat
from demokit.engine.camera import Camera
from demokit.engine.pipeline import PreparedMesh, View, draw_object
from demokit.engine.playback import Playback, SceneState
from demokit.engine.transform import Pose
from demokit.formats import model


def auto_camera(scene: model.Scene, fov: float = model.lens_to_fov(50.0)) -> Camera:
    """A camera that frames every mesh: from the front (−Y), a little above and to the side."""
    pts = [np.asarray(m.vertices, dtype=np.float64).reshape(-1, 3) for m in scene.meshes if len(m.vertices)]
    allp = np.concatenate(pts) if pts else np.zeros((1, 3))
    centre = (allp.min(axis=0) + allp.max(axis=0)) / 2.0
    radius = max(float(np.sqrt(((allp - centre) ** 2).sum(axis=1).max())), 1e-3)
    dist = radius / math.sin(math.radians(min(fov, 90.0)) / 2.0) * 1.1
    direction = np.array([0.35, -1.0, 0.45])
    direction /= np.linalg.norm(direction)
    return Camera(centre + direction * dist, centre, 0.0, fov, near=max(dist - radius * 2.0, dist * 1e-3, 1e-3))


class SceneDrawer:
    """Draws ``scene`` animated by ``vue`` into framebuffers.

    ``textures`` maps material names to ``(pixels, palette)``, over the scene's own (an
    imported glTF/OBJ scene brings its textures); ``default_texture`` covers the rest. ``camera`` names an ASC camera to use instead of the VUE viewport; ``fov``
    (degrees, horizontal) overrides the lens. Without lights in the scene a headlight
    (an omni light at the eye) keeps it visible. Colours go to ``palette_range`` only.
    """

    def __init__(
        self,
        scene: model.Scene,
        vue: model.Vue | None = None,
        *,
        textures: dict[str, mat.Texture] | None = None,
        default_texture: mat.Texture | None = None,
        shading: str = "gouraud",
        palette_range: tuple[int, int] = (0, 255),
        background=(0, 0, 0),
        pixel_aspect: float = 1.0,
        fov: float | None = None,
        camera: str | None = None,
        transpose_1998: bool = False,
        phong: dict | None = None,
    ):
        self.scene = scene
        self.shading = shading
        self.pixel_aspect = pixel_aspect
        self.fov = fov
        self.phong = phong
        self.playback = Playback(scene, vue, transpose_1998)
        self.meshes = [PreparedMesh.from_mesh(m) for m in scene.meshes]
        names = [n for m in scene.meshes for n in m.materials]
        textures = {**getattr(scene, "textures", {}), **(textures or {})}
        self.materials = mat.build(names, textures, default_texture, shading, palette_range, background)
        self._fixed_camera = self._named_camera(camera) if camera else None
        self._fallback_camera = auto_camera(scene) if not scene.cameras else Camera.from_model(scene.cameras[0])

    def _named_camera(self, name: str) -> Camera:
        for cam in self.scene.cameras:
            if cam.name == name:
                return Camera.from_model(cam)
        choices = ", ".join(c.name for c in self.scene.cameras) or "none in this scene"
        raise KeyError(f"camera {name!r} not found; cameras: {choices}")

    @property
    def frame_range(self) -> tuple[int, int]:
        return self.playback.frame_range

    def install_palette(self, fb) -> None:
        """Write the scene's colours into ``fb.palette`` (only inside the palette range)."""
        self.materials.install(fb.palette)

    def camera_at(self, state: SceneState) -> Camera:
        cam = self._fixed_camera or state.camera or self._fallback_camera
        if self.fov is not None:
            cam = Camera(cam.position, cam.target, cam.roll, self.fov, cam.near, cam.far, cam.up)
        return cam

    def draw(self, fb, frame: float = 0.0, camera: Camera | None = None, clear: bool = True) -> int:
        """Draw the scene at ``frame`` (fractional frames interpolate); returns pixels drawn.
        ``clear`` fills the background index and resets the depth buffer first."""
        state = self.playback.state(frame)
        cam = camera or self.camera_at(state)
        view = View.of(cam, fb.width, fb.height, self.pixel_aspect)
        lights = self._light_set(state, cam)
        if clear:
            fb.clear(self.materials.background)
            fb.clear_z()
        drawn = 0
        for obj in state.objects:
            mesh = self.meshes[obj.mesh] if obj.vertices is None else self.meshes[obj.mesh].with_vertices(obj.vertices)
            drawn += draw_object(fb, mesh, obj.pose, view, self.shading, self.materials, lights, self.phong)
        return drawn

    def _light_set(self, state: SceneState, cam: Camera) -> lighting.LightSet:
        lights = state.lights or [model.Light("headlight", cam.position.copy())]
        return lighting.LightSet.from_lights(lights, self.scene.ambient)


def draw_posed_mesh(
    fb,
    mesh: model.Mesh | PreparedMesh,
    pose: Pose,
    camera: Camera,
    materials: mat.Materials,
    shading: str = "gouraud",
    lights: list[model.Light] | None = None,
    ambient: float = 0.1,
    pixel_aspect: float = 1.0,
    phong: dict | None = None,
) -> int:
    """Draw one mesh with an object pose and a camera (for envmap / phong effects).

    Pass a :class:`PreparedMesh` to keep the per-mesh work (normals, planes) out of the
    frame loop. Without ``lights`` a headlight at the camera is used.
    """
    prepared = mesh if isinstance(mesh, PreparedMesh) else PreparedMesh.from_mesh(mesh)
    light_list = lights or [model.Light("headlight", np.asarray(camera.position, dtype=np.float64))]
    view = View.of(camera, fb.width, fb.height, pixel_aspect)
    return draw_object(
        fb, prepared, pose, view, shading, materials, lighting.LightSet.from_lights(light_list, ambient), phong
    )
