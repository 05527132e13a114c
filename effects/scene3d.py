"""A 3D Studio scene played by the engine: ASC geometry, VUE or key-file animation;
or a glTF / OBJ scene with the textures and (glTF) node animation its file carries.

The animation frame follows the clip's time at ``fps`` (30, as 3D Studio renders), or a
keyframed ``frame`` parameter when it is set (scrub, hold, play backwards, sync to a
beat). The camera is the animation's viewport, an ASC camera by name, or an ``eye`` /
``look_at`` pair given in the script. Materials get textures by name
(``textures: "SAND TEXTURE=SAND.BMP, METAL7.BMP"``), matched as ``demokit scene`` does.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.errors import InputError
from demokit.raster import SHADINGS

from ._common import colour, require_range, setting


def parse_texture_list(text: str) -> tuple[dict[str, str], list[str]]:
    """``"MAT=FILE, FILE2"`` → ({"MAT": "FILE"}, ["FILE2"]); commas or semicolons separate."""
    named: dict[str, str] = {}
    unnamed: list[str] = []
    for item in (part.strip() for part in text.replace(";", ",").split(",")):
        if not item:
            continue
        if "=" in item:
            material, _, file = (s.strip() for s in item.partition("="))
            if not material or not file:
                raise InputError(f"textures: {item!r} should be MATERIAL=FILE")
            named[material] = file
        else:
            unnamed.append(item)
    return named, unnamed


class Scene3D(Effect):
    """Plays a 3D Studio ASC scene with its VUE (or key-file) animation, or a glTF/OBJ
    scene with its own animation and textures, in any shading mode.

    Palette: the engine fills the clip's range with the materials' colours and shades
    (at least 9 entries; entry ``lo`` is the background).
    """

    name = "scene3d"
    params = {
        "scene": Param(
            "path",
            None,
            doc="the scene file: .asc, .gltf, .glb or .obj (or a .3d mesh)",
            suffixes=(".asc", ".3d", ".gltf", ".glb", ".obj"),
        ),
        "animation": Param(
            "path", None, doc="a .vue animation or a key file (.keys / .yaml); none: the scene as exported"
        ),
        "shading": Param("choice", "texture_gouraud", choices=SHADINGS, doc="how every mesh is drawn"),
        "textures": Param(str, "", doc="MATERIAL=IMAGE pairs, or images matched to materials by name, comma-separated"),
        "camera": Param(str, "", doc="name of an ASC camera to look through (empty: the animation's viewport)"),
        "eye": Param("vec3", None, min=-1e7, max=1e7, doc="camera position (world units, Z up); overrides the camera"),
        "look_at": Param("vec3", None, min=-1e7, max=1e7, doc="camera target when eye is given (default: the origin)"),
        "roll": Param(float, 0.0, min=-1e5, max=1e5, doc="camera roll in degrees when eye is given"),
        "fov": Param(float, 0.0, min=0.0, max=170.0, doc="horizontal field of view in degrees (0: the camera's lens)"),
        "fps": Param(float, 30.0, min=0.01, max=1000.0, doc="animation frames per second of clip time"),
        "frame": Param(float, -1.0, min=-1.0, max=1e7, doc="the animation frame to show (negative: follow the clock)"),
        "start_frame": Param(
            float, 0.0, min=0.0, max=1e7, doc="frame shown at the clip's start when following the clock"
        ),
        "loop": Param(bool, True, doc="wrap around at the animation's end (else hold the last frame)"),
        "background": Param("colour", "#000000", doc="colour of palette entry lo, where no triangle is"),
        "clear": Param(bool, True, doc="fill the screen with the background first (off: draw over lower layers)"),
        "transpose_1998": Param(bool, False, doc="apply VUE rotations transposed, as the 1998 engine did"),
    }
    MIN_RANGE = 9

    def setup(self, ctx: Context) -> None:
        from demokit.convert.keyfile import load_animation
        from demokit.engine.materials import match_textures
        from demokit.engine.scene_drawer import SceneDrawer
        from demokit.formats import load_scene, load_texture

        require_range(self, ctx.palette_range, self.MIN_RANGE)
        scene_path = setting(ctx, self, "scene")
        if not scene_path:
            raise InputError("effect 'scene3d' needs a scene file: set params.scene")
        scene = load_scene(ctx.asset(scene_path))
        animation = setting(ctx, self, "animation")
        vue = load_animation(ctx.asset(animation), float(setting(ctx, self, "fps"))) if animation else None
        named, unnamed = parse_texture_list(str(setting(ctx, self, "textures")))
        materials = [n for m in scene.meshes for n in m.materials]
        paths, default = match_textures(
            materials, {k: ctx.asset(v) for k, v in named.items()}, [ctx.asset(u) for u in unnamed]
        )
        cache: dict[Path, tuple[np.ndarray, np.ndarray]] = {}
        for p in [*paths.values(), *([default] if default else [])]:
            cache.setdefault(p, load_texture(p))
        try:
            self.drawer = SceneDrawer(
                scene,
                vue,
                textures={m: cache[p] for m, p in paths.items()},
                default_texture=cache[default] if default else None,
                shading=setting(ctx, self, "shading"),
                palette_range=ctx.palette_range,
                background=colour(setting(ctx, self, "background"), "background"),
                camera=setting(ctx, self, "camera") or None,
                transpose_1998=bool(setting(ctx, self, "transpose_1998")),
            )
        except (KeyError, ValueError) as e:
            raise InputError(f"scene {scene_path}: {e.args[0] if e.args else e}") from None
        self.first, self.last = self.drawer.frame_range
        self.loop = bool(setting(ctx, self, "loop"))
        self.clear = bool(setting(ctx, self, "clear"))

    def frame_at(self, frame: Frame) -> float:
        """The animation frame for this demo frame: the ``frame`` track, or clock × fps."""
        p = frame.params
        n = float(p["frame"])
        if n < 0:
            n = float(p["start_frame"]) + frame.local * float(p["fps"])
        span = self.last - self.first
        if self.loop:
            n = math.fmod(n, span + 1)  # frame `last` is held for one frame before `first` again
        return self.first + min(n, span)

    def camera(self, frame: Frame):
        """The script's eye/look_at camera, or None to use the scene's."""
        from demokit.engine.camera import Camera

        p = frame.params
        if p.get("eye") is None:
            return None
        target = np.zeros(3) if p.get("look_at") is None else np.asarray(p["look_at"], dtype=np.float64)
        eye = np.asarray(p["eye"], dtype=np.float64)
        if np.allclose(eye, target):
            target = eye + np.array([0.0, 1.0, 0.0])
        fov = float(p["fov"]) or 60.0
        return Camera(eye, target, float(p["roll"]), fov, near=max(float(np.linalg.norm(target - eye)) * 1e-3, 1e-3))

    def draw(self, frame: Frame) -> None:
        p = frame.params
        r = self.drawer
        r.fov = float(p["fov"]) or None
        r.install_palette(frame.fb)
        r.draw(frame.fb, self.frame_at(frame), camera=self.camera(frame), clear=self.clear)


EFFECTS = [Scene3D]
