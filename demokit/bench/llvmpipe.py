"""LUDWIG against Mesa's llvmpipe: the same scene, frame and size, timed interleaved.

demokit draws the Beethoven bust of PC Underground 9/98 (LUDWIG.ASC with its LUDWIG.VUE,
TEXTURE.BMP, textured Gouraud) through the whole engine pipeline: playback, transforms,
culling, lighting, clipping and the rasterizer, into its 8-bit framebuffer. llvmpipe (the
software OpenGL driver people compare with) draws the same mesh from the same camera and
pose with a vertex shader doing the transform and a Gouraud headlight, a fragment shader
sampling the texture (nearest) times the intensity, a depth test and back-face culling,
into an RGBA framebuffer; its frame ends at ``glFinish``. Its thread count is
``LP_NUM_THREADS``, every core unless already set (demokit's is ``--threads``). moderngl drives it
headless through EGL (``pip install 'demokit[bench]'``).
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

if TYPE_CHECKING:
    import moderngl

#: The VUE frame both renderers draw (the bust turned three-quarters, filling the view).
FRAME = 200.0
SIZES = ((640, 480), (1920, 1080))

VERTEX_SHADER = """
#version 330
uniform mat4 model_view;
uniform mat4 projection;
uniform vec3 eye_light;
in vec3 position;
in vec3 normal;
in vec2 uv;
out vec2 v_uv;
out float v_light;
void main() {
    vec4 p = model_view * vec4(position, 1.0);
    vec3 n = normalize(mat3(model_view) * normal);
    v_light = clamp(0.15 + 0.85 * abs(dot(n, normalize(eye_light - p.xyz))), 0.0, 1.0);
    v_uv = uv / 256.0;
    gl_Position = projection * p;
}
"""
FRAGMENT_SHADER = """
#version 330
uniform sampler2D tex;
in vec2 v_uv;
in float v_light;
out vec4 colour;
void main() {
    colour = vec4(texture(tex, v_uv).rgb * v_light, 1.0);
}
"""


def find(folder: Path, name: str) -> Path:
    """``name`` in ``folder`` or its ``derived`` subfolder (where the shared data keeps LUDWIG.ASC)."""
    from demokit.errors import InputError

    for path in (folder / name, folder / "derived" / name):
        if path.is_file():
            return path
    raise InputError(f"{name} not found here or in derived/ (expected the PC Underground 9/98 data)", folder)


def ludwig_drawer(folder: Path, shading: str = "texture_gouraud"):
    """demokit's engine set up for LUDWIG.ASC + LUDWIG.VUE with TEXTURE.BMP on every material."""
    from demokit.convert.keyfile import load_animation
    from demokit.engine.scene_drawer import SceneDrawer
    from demokit.formats import load_scene, load_texture

    scene = load_scene(find(folder, "LUDWIG.ASC"))
    vue = load_animation(find(folder, "LUDWIG.VUE"))
    return SceneDrawer(scene, vue, default_texture=load_texture(find(folder, "TEXTURE.BMP")), shading=shading)


def gl_projection(proj, width: int, height: int) -> np.ndarray:
    """The OpenGL clip matrix (column-major order for moderngl) of a raster Projection:
    the same pixel for every camera-space point, y flipped from screen-down to GL-up."""
    near, far = proj.near, min(proj.far, 1e5)
    m = np.zeros((4, 4))
    m[0, 0], m[0, 2] = 2 * proj.fx / width, 2 * proj.cx / width - 1
    m[1, 1], m[1, 2] = 2 * proj.fy / height, 1 - 2 * proj.cy / height
    m[2, 2], m[2, 3] = (far + near) / (far - near), -2 * far * near / (far - near)
    m[3, 2] = 1.0
    return m


class LlvmpipeScene:
    """The renderer's meshes uploaded to llvmpipe once; :meth:`draw` draws one frame."""

    def __init__(self, renderer, width: int, height: int) -> None:
        from demokit.framebuffer import Framebuffer
        from demokit.raster import threads

        os.environ.setdefault("LP_NUM_THREADS", str(threads.cores()))
        import moderngl

        self.ctx = moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
        self.renderer = renderer
        self.width, self.height = width, height
        self.prog = self.ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        self.fbo = self.ctx.simple_framebuffer((width, height), components=4)
        palette = Framebuffer(1, 1)
        renderer.install_palette(palette)
        look = renderer.materials.look(renderer.meshes[0].groups[0].material)
        rgb = np.ascontiguousarray(palette.palette[look.texture].astype(np.uint8))  # rows are v, as in demokit
        self.tex = self.ctx.texture((256, 256), 3, rgb.tobytes())
        self.tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.vaos = []
        for mesh in renderer.meshes:
            data = np.column_stack([mesh.vertices, mesh.normals, mesh.uv]).astype("f4")
            vbo = self.ctx.buffer(data.tobytes())
            ibo = self.ctx.buffer(mesh.faces.astype("i4").tobytes())
            self.vaos.append(
                self.ctx.vertex_array(self.prog, [(vbo, "3f 3f 2f", "position", "normal", "uv")], index_buffer=ibo)
            )

    def draw(self, frame: float) -> None:
        from demokit.engine.pipeline import View

        state = self.renderer.playback.state(frame)
        view = View.of(self.renderer.camera_at(state), self.width, self.height)
        self.fbo.use()
        self.ctx.enable(self.ctx.DEPTH_TEST | self.ctx.CULL_FACE)
        self.fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        self._uniform("projection").write(
            gl_projection(view.projection, self.width, self.height).T.astype("f4").tobytes()
        )
        self._uniform("eye_light").value = (0.0, 0.0, 0.0)
        self.tex.use(0)
        for obj in state.objects:
            mv = np.eye(4)
            mv[:3, :3] = view.rotation @ obj.pose.matrix
            mv[:3, 3] = view.rotation @ obj.pose.translation + view.translation
            self._uniform("model_view").write(mv.T.astype("f4").tobytes())
            self.vaos[obj.mesh].render()
        self.ctx.finish()

    def _uniform(self, name: str) -> moderngl.Uniform:
        return cast("moderngl.Uniform", self.prog[name])

    def picture(self) -> np.ndarray:
        """The last frame as (H, W, 3) RGB, top row first."""
        raw = np.frombuffer(self.fbo.read(components=3), dtype=np.uint8)
        return raw.reshape(self.height, self.width, 3)[::-1]

    def release(self) -> None:
        self.ctx.release()


def _demokit_threads() -> int:
    from demokit.raster import threads

    return threads.now()


def run(folder: Path, sizes=SIZES, runs: int = 15, frame: float = FRAME) -> list[dict]:
    """Per size: median ms per frame of demokit and of llvmpipe, timed alternately, and the ratio."""
    from demokit.framebuffer import Framebuffer
    from demokit.raster import bands

    renderer = ludwig_drawer(folder)
    out = []
    for width, height in sizes:
        fb = Framebuffer(width, height)
        renderer.install_palette(fb)
        gl = LlvmpipeScene(renderer, width, height)
        try:
            pixels = renderer.draw(fb, frame)  # warm-up: kernels, shaders
            gl.draw(frame)
            ours, theirs = [], []
            for _ in range(runs):
                t0 = time.perf_counter()
                renderer.draw(fb, frame)
                ours.append((time.perf_counter() - t0) * 1e3)
                bands.rest()  # demokit's helpers stop busy-waiting: llvmpipe gets both cores
                t1 = time.perf_counter()
                gl.draw(frame)
                theirs.append((time.perf_counter() - t1) * 1e3)
        finally:
            gl.release()
        d, g = statistics.median(ours), statistics.median(theirs)
        out.append(
            {
                "suite": "llvmpipe",
                "size": f"{width}x{height}",
                "frame": frame,
                "pixels": int(pixels),
                "threads": _demokit_threads(),
                "lp_num_threads": int(os.environ.get("LP_NUM_THREADS", "0") or 0),
                "demokit_ms": round(d, 3),
                "llvmpipe_ms": round(g, 3),
                "ratio": round(d / g, 3),
                "demokit_ms_iqr": round(_iqr(ours), 3),
                "llvmpipe_ms_iqr": round(_iqr(theirs), 3),
                "runs": runs,
            }
        )
    return out


def _iqr(ms: list[float]) -> float:
    q1, q3 = np.percentile(ms, [25, 75])
    return float(q3 - q1)
