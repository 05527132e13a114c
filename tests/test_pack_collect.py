"""demokit.pack: collecting what a demo uses, writing the archive, and playing it packed."""

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from sound import write_tone
from test_scene_cli import TINY_ASC

from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.pack import MANIFEST, Collection, archive_bytes, collect, open_archive, write_archive
from demokit.runner import Runner
from demokit.script import load_demo

PLUGIN = """
import numpy as np
from demokit import Effect, hookimpl


class Bands(Effect):
    name = "bands"

    def draw(self, frame):
        frame.fb.pixels[:] = (np.arange(frame.fb.width) + int(frame.t * 10)) % 7 + 1


@hookimpl
def register_effects(register):
    register(Bands)
"""

SCRIPT = """
screen: {size: 32x24}
assets: data
music: song.wav
clips:
  - {effect: image, start: 0, end: 1, params: {image: sky.png}}
  - {effect: image, start: 0.5, end: 1.5, layer: 1, palette: [100, 160], params: {image: far.png, fit: contain}}
  - {effect: bands, start: 1.5, end: 2}
"""


def make_png(path: Path, seed: int) -> Path:
    from demokit.pngio import write_indexed

    rng = np.random.default_rng(seed)
    palette = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    write_indexed(path, rng.integers(0, 256, (16, 16), dtype=np.uint8), palette)
    return path


def make_demo(tmp_path: Path) -> tuple[Path, Path]:
    """A demo using its own folder (music), an ``assets:`` folder, an ``--assets`` folder and a plugin."""
    root = tmp_path / "demo"
    (root / "data").mkdir(parents=True)
    (root / "plugins").mkdir()
    (root / "plugins" / "bands.py").write_text(PLUGIN)
    write_tone(root / "song.wav", 0.5)
    make_png(root / "data" / "sky.png", 1)
    extra = tmp_path / "elsewhere"
    extra.mkdir()
    make_png(extra / "far.png", 2)
    (root / "demo.yaml").write_text(SCRIPT)
    return root / "demo.yaml", extra


@pytest.fixture
def demo_dir(tmp_path: Path) -> tuple[Path, Path]:
    return make_demo(tmp_path)


def frames(script: Path, assets=(), times=(0.2, 0.7, 1.2, 1.7)) -> list[np.ndarray]:
    demo = load_demo(script, assets=assets)
    runner = Runner(demo)
    out = []
    for t in times:
        fb = Framebuffer(demo.width, demo.height)
        runner.render(t, fb)
        out.append(fb.palette[fb.pixels])
    return out


def test_collect_names_every_file_as_play_finds_it(demo_dir):
    script, extra = demo_dir
    c = collect(script, [extra])
    assert c.problems == []
    assert c.files == {
        "demo.yaml": script,
        "song.wav": script.parent.resolve() / "song.wav",
        "data/sky.png": script.parent.resolve() / "data" / "sky.png",
        "far.png": extra.resolve() / "far.png",
        "plugins/bands.py": script.parent / "plugins" / "bands.py",
    }
    assert c.folders == ["data"]
    assert c.effects["image"]["package"] == "demokit"
    assert c.effects["bands"] == {"plugin": "plugins/bands.py"}
    assert c.packages["numpy"] == np.__version__  # the plugin imports numpy


def test_a_relative_script_name_collects_the_files_effects_resolve(tmp_path, monkeypatch):
    """``demokit pack demos/x.yaml`` (and ``render --jobs``, which packs) run from another
    folder: a texture scene3d resolves beside the script was left out of the archive."""
    root = tmp_path / "demos"
    root.mkdir()
    make_png(root / "stone.png", 3)
    (root / "tri.asc").write_text(TINY_ASC)
    clip = "{effect: scene3d, start: 0, end: 1, params: {scene: tri.asc, textures: RED=stone.png}}"
    (root / "x.yaml").write_text(f"screen: {{size: 16x8}}\nclips:\n  - {clip}\n")
    monkeypatch.chdir(tmp_path)
    c = collect(Path("demos/x.yaml"))
    assert c.problems == []
    assert set(c.files) == {"x.yaml", "tri.asc", "stone.png"}


def test_the_manifest_lists_sizes_hashes_versions_and_effects(demo_dir):
    import hashlib

    script, extra = demo_dir
    data = archive_bytes(collect(script, [extra]))
    with zipfile.ZipFile(__import__("io").BytesIO(data)) as zf:
        manifest = json.loads(zf.read(MANIFEST))
        names = sorted(zf.namelist())
    assert manifest["script"] == "demo.yaml" and manifest["format"] == 1
    assert manifest["demokit"] == __import__("demokit").__version__
    assert sorted(e["path"] for e in manifest["files"]) == sorted(n for n in names if n != MANIFEST)
    sky = next(e for e in manifest["files"] if e["path"] == "data/sky.png")
    raw = (script.parent / "data" / "sky.png").read_bytes()
    assert sky["size"] == len(raw) and sky["sha256"] == hashlib.sha256(raw).hexdigest()
    assert set(manifest["effects"]) == {"image", "bands"}


def test_packing_twice_gives_the_same_bytes(demo_dir):
    script, extra = demo_dir
    assert archive_bytes(collect(script, [extra])) == archive_bytes(collect(script, [extra]))


def test_a_packed_demo_draws_the_same_frames_without_any_assets_option(demo_dir, tmp_path):
    script, extra = demo_dir
    out = tmp_path / "sunrise.zip"
    write_archive(collect(script, [extra]), out)
    unpacked = open_archive(out, folder=tmp_path)
    assert unpacked.name == "demo.yaml" and unpacked.parent.parent == tmp_path
    for a, b in zip(frames(script, [extra]), frames(unpacked), strict=True):
        np.testing.assert_array_equal(a, b)
    assert load_demo(unpacked).music == unpacked.parent / "song.wav"
    from_bytes = open_archive(archive_bytes(collect(script, [extra])), folder=tmp_path)
    assert from_bytes.read_bytes() == script.read_bytes()


def break_demo(script: Path, tmp_path: Path) -> Path:
    """Give the demo three problems: a missing file, an absolute path, a plugin import that is not installed."""
    absolute = make_png(tmp_path / "abs.png", 3)
    (script.parent / "plugins" / "needs.py").write_text("import numpy\nimport no_such_module_xyz\n")
    script.write_text(
        SCRIPT
        + f"  - {{effect: image, start: 2, end: 3, params: {{image: {absolute}}}}}\n"
        + "  - {effect: image, start: 3, end: 4, params: {image: missing.png}}\n"
    )
    return absolute


def test_every_problem_is_reported_at_once(demo_dir, tmp_path):
    script, extra = demo_dir
    absolute = break_demo(script, tmp_path)
    problems = collect(script, [extra]).problems
    assert any("missing.png" in p and "not found" in p for p in problems)
    assert any(str(absolute) in p and "absolute path" in p for p in problems)
    assert any("needs.py:2:" in p and "no_such_module_xyz" in p and "not installed" in p for p in problems)
    with pytest.raises(ValueError):
        archive_bytes(collect(script, [extra]))


def test_a_name_that_would_find_another_file_once_packed_is_refused(demo_dir):
    script, extra = demo_dir
    make_png(script.parent / "data" / "far.png", 4)  # --assets wins here; unpacked, data/ would
    script.write_text(SCRIPT + "  - {effect: image, start: 2, end: 3, params: {image: data/far.png}}\n")
    problems = collect(script, [extra]).problems
    assert len(problems) == 1 and "'far.png' would find 'data/far.png' in the archive" in problems[0]


def test_two_files_with_one_archive_name_are_refused(demo_dir):
    script, extra = demo_dir
    (extra / "data").mkdir()
    make_png(extra / "data" / "sky.png", 5)
    script.write_text(SCRIPT + "  - {effect: image, start: 2, end: 3, params: {image: data/sky.png}}\n")
    problems = collect(script, [extra]).problems
    assert len(problems) == 1 and "two files would be 'data/sky.png'" in problems[0]


def test_assets_folder_outside_the_script_folder_is_refused(demo_dir):
    script, extra = demo_dir
    script.write_text(SCRIPT.replace("assets: data", f"assets: [data, {extra}]"))
    assert any("outside the script's folder" in p for p in collect(script).problems)


def test_an_effect_that_is_not_installed_names_its_package(demo_dir, tmp_path):
    script, _ = demo_dir
    script.write_text("clips:\n  - {effect: solid, start: 0, end: 1}\n")
    c = Collection("demo.yaml", {"demo.yaml": script})
    c.effects = {"stripes": {"plugin": "stripes", "package": "demokit-stripes", "version": "1.2"}}
    with pytest.raises(
        InputError,
        match=r"needs effect .stripes. from package .demokit-stripes. \(pip install .demokit-stripes==1\.2.\), not installed",
    ):
        open_archive(archive_bytes(c), folder=tmp_path)
