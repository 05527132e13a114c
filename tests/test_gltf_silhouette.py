"""Silhouettes of the glTF corpus against an independent renderer: Mesa's llvmpipe
through moderngl (headless EGL), IoU ≥ 0.995 of the binary coverage masks.

The reference side reads each file with pygltflib and numpy alone (its own accessor
decoding, node matrices and LINEAR/slerp sampling, in glTF's Y-up space) and lets the
GPU rasterise; only the camera (view matrix and lens) is taken from demokit, so both
draw the same view. demokit's mask is where its depth buffer was written.
"""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest

from demokit.engine.scene_drawer import SceneDrawer
from demokit.formats import load_scene
from demokit.framebuffer import Framebuffer

W, H = 320, 240
CASES = [
    ("BoxAnimated", [0.0, 0.6, 1.4, 2.2, 3.3]),
    ("AnimatedTriangle", [0.0, 0.1, 0.3, 0.55, 0.9]),
    ("Duck", [0.0]),
    ("BoxTextured", [0.0]),
    ("Cameras", [0.0]),
]
GLTF_TO_ENGINE = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
DTYPES = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


@pytest.fixture(scope="module")
def gl():
    import moderngl  # a test dependency: missing, it is an error, not a skip

    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as e:  # any EGL start-up failure: there is no reference renderer here
        pytest.skip(f"EGL cannot start here ({type(e).__name__}: {e}); needs libegl1 libgl1-mesa-dri libegl-mesa0")
    yield ctx
    ctx.release()


def reference_triangles(gltf, t: float) -> np.ndarray:
    """(M, 3, 3) world triangles in glTF space at time t, front faces counter-clockwise."""
    blobs = [base64.b64decode(b.uri.split(",", 1)[1]) for b in gltf.buffers]

    def read(i):
        acc = gltf.accessors[i]
        view = gltf.bufferViews[acc.bufferView]
        dtype = np.dtype(DTYPES[acc.componentType])
        width = WIDTH[acc.type]
        stride = view.byteStride or dtype.itemsize * width
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        raw = np.frombuffer(
            blobs[view.buffer], np.uint8, offset=start, count=stride * (acc.count - 1) + dtype.itemsize * width
        )
        rows = [raw[k * stride : k * stride + dtype.itemsize * width].view(dtype) for k in range(acc.count)]
        return np.array(rows, np.float64).reshape(acc.count, width)

    animated = {}
    for anim in (gltf.animations or [])[:1]:
        for ch in anim.channels:
            s = anim.samplers[ch.sampler]
            times, values = read(s.input)[:, 0], read(s.output)
            animated[ch.target.node, ch.target.path] = sample_linear(times, values, t, ch.target.path == "rotation")

    def local(n):
        node = gltf.nodes[n]
        if node.matrix is not None:
            return np.array(node.matrix, float).reshape(4, 4).T
        tr = animated.get((n, "translation"), node.translation or [0, 0, 0])
        x, y, z, w = animated.get((n, "rotation"), node.rotation or [0, 0, 0, 1])
        sc = animated.get((n, "scale"), node.scale or [1, 1, 1])
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        m = np.eye(4)
        m[:3, :3] = rot * np.asarray(sc, float)
        m[:3, 3] = tr
        return m

    tris = []
    stack = [(n, np.eye(4)) for n in gltf.scenes[gltf.scene or 0].nodes]
    while stack:
        n, parent = stack.pop()
        world = parent @ local(n)
        stack.extend((c, world) for c in gltf.nodes[n].children or [])
        if gltf.nodes[n].mesh is None:
            continue
        for prim in gltf.meshes[gltf.nodes[n].mesh].primitives:
            pos = read(prim.attributes.POSITION)
            idx = read(prim.indices)[:, 0].astype(int) if prim.indices is not None else np.arange(len(pos))
            p = pos @ world[:3, :3].T + world[:3, 3]
            tris.append(p[idx.reshape(-1, 3)])
    return np.concatenate(tris)


def sample_linear(times, values, t, rotation):
    if t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    j = int(np.searchsorted(times, t, side="right"))
    u = (t - times[j - 1]) / (times[j] - times[j - 1])
    a, b = values[j - 1], values[j]
    if not rotation:
        return a + u * (b - a)
    if a @ b < 0:
        b = -b
    angle = math.acos(min(1.0, float(a @ b)))
    if angle < 1e-9:
        return a
    return (math.sin((1 - u) * angle) * a + math.sin(u * angle) * b) / math.sin(angle)


def gl_mask(ctx, triangles_gltf, camera) -> np.ndarray:
    """Coverage of the triangles seen through demokit's camera, rasterised by llvmpipe."""
    r, t = camera.world_to_camera()
    cam = (triangles_gltf.reshape(-1, 3) @ GLTF_TO_ENGINE.T) @ r.T + t  # x right, y up, z forward
    fx, fy, cx, cy = camera.projection_params(W, H)
    n, f = camera.near, min(camera.far, 1e6)
    x, y, z = cam[:, 0], cam[:, 1], cam[:, 2]
    clip = np.column_stack(
        [
            (fx * x + cx * z) / (W / 2) - z,
            z - (cy * z - fy * y) / (H / 2),
            (f + n) / (f - n) * z - 2 * f * n / (f - n),
            z,
        ]
    ).astype("f4")
    prog = ctx.program(
        vertex_shader="#version 330\nin vec4 p; void main() { gl_Position = p; }",
        fragment_shader="#version 330\nout vec4 c; void main() { c = vec4(1.0); }",
    )
    vbo = ctx.buffer(clip.tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "4f", "p")])
    fbo = ctx.simple_framebuffer((W, H), components=1)
    fbo.use()
    fbo.clear(0.0)
    ctx.enable(ctx.CULL_FACE)
    ctx.front_face = "ccw"
    vao.render()
    img = np.frombuffer(fbo.read(components=1), np.uint8).reshape(H, W)[::-1]
    for obj in (vao, vbo, fbo, prog):
        obj.release()
    return img > 0


@pytest.mark.parametrize(("name", "times"), CASES)
def test_silhouette_matches_llvmpipe(gl, shared_data, name, times):
    import pygltflib

    path = shared_data / "gltf" / f"{name}.gltf"
    gltf = pygltflib.GLTF2().load(str(path))
    drawer = SceneDrawer(load_scene(path), shading="flat")
    fb = Framebuffer(W, H)
    for t in times:
        drawer.draw(fb, t * 30.0)
        ours = fb.zbuf > 0
        camera = drawer.camera_at(drawer.playback.state(t * 30.0))
        ref = gl_mask(gl, reference_triangles(gltf, t), camera)
        union = (ours | ref).sum()
        iou = (ours & ref).sum() / union if union else 1.0
        assert ref.sum() > 200 or name == "AnimatedTriangle", f"{name} t={t}: the reference sees too little"
        assert iou >= 0.995, f"{name} t={t}: IoU {iou:.4f} ({(ours ^ ref).sum()} pixels differ of {union})"


def obj_triangles(path) -> np.ndarray:
    """The OBJ's faces read independently: v lines and fan-triangulated f lines, Y up."""
    vertices, tris = [], []
    for line in path.read_text().splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            vertices.append([float(w) for w in words[1:4]])
        elif words[:1] == ["f"]:
            idx = [int(w.split("/")[0]) - 1 for w in words[1:]]
            tris.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.array(vertices)[np.array(tris)]


@pytest.mark.parametrize("name", ["pcu_200310/beethoven.obj", "spot/spot_triangulated.obj"])
def test_obj_silhouette_matches_llvmpipe(gl, shared_data, name):
    path = shared_data / name
    drawer = SceneDrawer(load_scene(path), shading="flat")
    fb = Framebuffer(W, H)
    drawer.draw(fb, 0.0)
    ours = fb.zbuf > 0
    ref = gl_mask(gl, obj_triangles(path), drawer.camera_at(drawer.playback.state(0.0)))
    iou = (ours & ref).sum() / (ours | ref).sum()
    assert ref.sum() > 5000 and iou >= 0.995, f"{name}: IoU {iou:.4f}"
