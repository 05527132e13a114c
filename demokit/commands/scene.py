"""Preview a 3D Studio export: one frame to a PNG, a window that plays it, or a benchmark.

Examples:
  demokit scene LUDWIG.ASC --vue LUDWIG.VUE --texture TEXTURE.BMP -o bust.png
  demokit scene PCMAG.ASC --vue PCMAG.VUE --frame 250 --texture SAND.BMP \\
      --texture BENEDETI.BMP --texture METAL7.BMP --texture "SKY TEXTURE=SKY.BMP" -o temple.png
  demokit scene LUDWIG.ASC --vue LUDWIG.VUE --shading gouraud      (window: Space, ←/→, Esc)
  demokit scene LUDWIG.ASC --vue LUDWIG.VUE --texture TEXTURE.BMP --bench 200
  demokit scene BoxAnimated.gltf --time 1.5 -o box.png      (glTF/OBJ: textures come from the file)

--texture MATERIAL=IMAGE maps a material by name; a bare IMAGE goes to the materials
whose name contains its file name (SAND.BMP → "SAND TEXTURE"), else to every material.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from functools import partial
from pathlib import Path

from demokit import palette as pal
from demokit import pngio
from demokit.commands._options import add_threads, parse_size
from demokit.errors import InputError, UsageError
from demokit.formats.model import MAX_FOV, MIN_FOV


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_threads(p)
    p.add_argument("file", type=Path, help="scene: .asc, .gltf, .glb or .obj (or a .3d mesh)")
    p.add_argument("--vue", type=Path, help="animation to play on the scene: a .vue file, or a key file (.keys)")
    p.add_argument(
        "--frame", type=float, default=None, help="frame to render (fractions interpolate); default: the first"
    )
    p.add_argument(
        "--time", type=float, default=None, help="time in seconds to render (frame = time × 30); instead of --frame"
    )
    p.add_argument("--size", default="640x480", help="image size WxH (default 640x480)")
    p.add_argument(
        "--shading",
        default=None,
        metavar="MODE",
        help="flat, gouraud, texture_affine, texture_persp, texture_gouraud, envmap, phong_env or phong "
        "(default: texture_gouraud with a texture, else gouraud)",
    )
    p.add_argument("--fov", type=float, default=None, help="horizontal field of view in degrees (overrides the lens)")
    p.add_argument(
        "--texture", action="append", default=[], metavar="[MATERIAL=]IMAGE", help="texture image (repeatable)"
    )
    p.add_argument("--camera", default=None, metavar="NAME", help="use this ASC camera instead of the VUE's")
    p.add_argument("--background", default="#000000", metavar="#RRGGBB", help="colour where no triangle is drawn")
    p.add_argument("--compat-1998", action="store_true", help="apply VUE rotations transposed, as the 1998 engine did")
    p.add_argument("-o", "--output", type=Path, help="write this frame as an 8-bit PNG instead of opening a window")
    p.add_argument(
        "--bench", type=int, default=None, metavar="FRAMES", help="render FRAMES frames and print the median time"
    )


def build_drawer(args):
    """Load the files named on the command line and set up the engine for them."""
    from demokit.convert.keyfile import load_animation
    from demokit.engine import materials as mat
    from demokit.engine.scene_drawer import SceneDrawer
    from demokit.formats import load_scene, load_texture

    for path in [args.file, args.vue]:
        if path is not None and not path.is_file():
            raise InputError("file not found", path)
    scene = load_scene(args.file)
    vue = load_animation(args.vue) if args.vue else None
    names = list(dict.fromkeys(n for m in scene.meshes for n in m.materials))
    named, unnamed = _texture_args(args.texture, names)
    by_material, default_path = mat.match_textures(names, named, unnamed)
    loaded: dict[Path, mat.Texture] = {}

    def tex(path: Path) -> mat.Texture:
        if path not in loaded:
            if not path.is_file():
                raise InputError("texture file not found", path)
            loaded[path] = load_texture(path)
        return loaded[path]

    textures = {m: tex(p) for m, p in by_material.items()}
    default = tex(default_path) if default_path else None
    textured = textures or getattr(scene, "textures", None) or default is not None
    shading = args.shading or ("texture_gouraud" if textured else "gouraud")
    try:
        background = pal.parse_colour(args.background)
    except ValueError as e:
        raise UsageError(f"--background: {e}") from None
    if args.fov is not None and not MIN_FOV <= args.fov <= MAX_FOV:
        raise UsageError(f"--fov {args.fov:g}: expected {MIN_FOV:g} to {MAX_FOV:g} degrees")
    try:
        return SceneDrawer(
            scene,
            vue,
            textures=textures,
            default_texture=default,
            shading=shading,
            background=background,
            fov=args.fov,
            camera=args.camera,
            transpose_1998=args.compat_1998,
        )
    except KeyError as e:
        raise UsageError(f"--camera: {e.args[0]}") from None


def _texture_args(values: list[str], materials: list[str]) -> tuple[dict[str, Path], list[Path]]:
    named, unnamed = {}, []
    upper = {m.upper() for m in materials}
    for value in values:
        name, sep, image = value.partition("=")
        if not sep:
            unnamed.append(Path(value))
            continue
        if name.upper() not in upper:
            raise UsageError(
                f"--texture {value!r}: no material {name!r} in the scene; materials: {', '.join(materials) or 'none'}"
            )
        named[name] = Path(image)
    return named, unnamed


def run(args) -> int:
    from demokit.engine.playback import CLIP_FPS
    from demokit.framebuffer import Framebuffer
    from demokit.raster import SHADINGS

    width, height = parse_size(args.size, limit=8192)
    if args.shading is not None and args.shading not in SHADINGS:
        raise UsageError(f"--shading {args.shading!r}: expected one of {', '.join(SHADINGS)}")
    if args.bench is not None and args.bench < 1:
        raise UsageError(f"--bench {args.bench}: expected a number of frames >= 1")
    if args.output is not None:
        _check_output(args)
    drawer = build_drawer(args)
    first, last = drawer.frame_range
    frame = first if args.frame is None else args.frame
    if args.time is not None:
        if args.frame is not None:
            raise UsageError("--frame and --time: give one of them")
        frame = args.time * CLIP_FPS
        if not first <= frame <= last:
            raise UsageError(f"--time {args.time:g}: expected seconds in 0..{last / CLIP_FPS:g}")
    if not first <= frame <= last:
        raise UsageError(f"--frame {args.frame:g}: expected a frame in {first}..{last}")
    fb = Framebuffer(width, height)
    drawer.install_palette(fb)
    _prepare(drawer, fb, [frame] if args.output is not None else [frame, first, (first + last) / 2, last])
    if args.bench is not None:
        return _bench(drawer, fb, args.bench, first, last)
    if args.output is not None:
        drawer.draw(fb, frame)
        pngio.write_indexed(args.output, fb.pixels, fb.palette)
        print(f"wrote {args.output} ({width}x{height}, frame {frame:g}, {drawer.shading})")
        return 0
    from demokit.player import scene_preview

    display = scene_preview.open_display(width, height, f"demokit scene: {args.file.name}")
    try:
        scene_preview.play(drawer, fb, display, start=frame)
    finally:
        display.close()
    return 0


def _prepare(drawer, fb, frames: list[float]) -> None:
    """Compile (first run) or load the kernels before anything is shown or timed, with
    "first run only" progress on the terminal when numba really compiles."""
    from demokit import warmup

    steps = [warmup.Step(f"{drawer.shading} frame {f:g}", partial(drawer.draw, fb, f)) for f in frames]
    warmup.on_terminal(steps, sys.stderr, "demokit scene", unit="frame")


def _check_output(args) -> None:
    out = args.output
    if out.suffix.lower() != ".png":
        raise UsageError(f"-o {out}: expected a .png file name")
    if not out.parent.is_dir() and str(out.parent) not in ("", "."):
        raise InputError("output folder does not exist", out.parent)
    inputs = [args.file, args.vue, *(Path(t.partition("=")[2] or t) for t in args.texture)]
    if any(p is not None and p.exists() and out.exists() and p.resolve() == out.resolve() for p in inputs):
        raise UsageError(f"-o {out}: refusing to overwrite an input file")


def _bench(drawer, fb, frames: int, first: int, last: int) -> int:
    """Time the whole pipeline (playback, matrices, lighting, clipping, raster) per frame."""
    count = last - first + 1
    drawer.draw(fb, first)  # warm-up: loads the compiled kernels
    times = []
    for i in range(frames):
        t0 = time.perf_counter()
        drawer.draw(fb, first + i % count)
        times.append(time.perf_counter() - t0)
    faces = sum(len(m.faces) for m in drawer.meshes)
    print(f"{len(drawer.meshes)} meshes, {faces} faces, {fb.width}x{fb.height}, {drawer.shading}, {frames} frames")
    print(f"ms/frame min {min(times) * 1e3:.3f} max {max(times) * 1e3:.3f}")
    print(f"ms/frame median {statistics.median(times) * 1e3:.3f}")
    return 0
