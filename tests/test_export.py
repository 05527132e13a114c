"""The renderer: deterministic PNG frames, video with music, safe outputs, the CLI."""

import io
import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest
from sound import write_tone

from demokit import export, pngio
from demokit.bench import parts
from demokit.cli import main
from demokit.errors import InputError, UsageError
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import at_size, load_demo

SCRIPT = """\
screen: {size: 32x20}
tempo: {bpm: 120}
palette:
  - {range: [0, 255], gradient: ["#000000", "#ff0000", "#ffff00", "#0000ff"]}
MUSIC
clips:
  - {effect: plasma, name: sky, start: 0, end: 2, params: {speed: 2}}
  - {effect: solid, start: 1, end: 2, layer: 1, params: {index: 90, top: 0.25, bottom: 0.5}}
"""


@pytest.fixture
def script(tmp_path, write_script):
    write_tone(tmp_path / "song.wav", seconds=3.0)
    return write_script(SCRIPT.replace("MUSIC", "music: song.wav"))


def frames_of(folder: Path) -> list[Path]:
    return sorted(folder.iterdir())


def test_png_frames_are_numbered_8bit_and_identical_across_renders(script, tmp_path):
    demo = load_demo(script)
    assert export.render(demo, tmp_path / "a", fps=10, progress=None) == 20
    assert export.render(load_demo(script), tmp_path / "b", fps=10, progress=None) == 20
    a, b = frames_of(tmp_path / "a"), frames_of(tmp_path / "b")
    assert [p.name for p in a] == [f"frame_{k:06d}.png" for k in range(20)] == [p.name for p in b]
    assert all(p.read_bytes() == q.read_bytes() for p, q in zip(a, b, strict=True))
    pixels, palette = pngio.read_indexed(a[15])
    fb = Framebuffer(32, 20)
    Runner(demo).render(1.5, fb)
    assert np.array_equal(pixels, fb.pixels) and np.array_equal(palette, fb.palette)


def test_start_end_and_scale_select_and_enlarge_frames(script, tmp_path):
    demo = load_demo(script)
    assert export.render(demo, tmp_path / "f", fps=8, start=0.5, end=1.0, scale=3, progress=None) == 4
    pixels, _ = pngio.read_indexed(tmp_path / "f" / "frame_000002.png")
    fb = Framebuffer(32, 20)
    Runner(demo).render(0.5 + 2 / 8, fb)
    assert np.array_equal(pixels, np.repeat(np.repeat(fb.pixels, 3, 0), 3, 1))


def test_size_draws_the_frames_at_that_size(script, tmp_path):
    """``render --size`` as ``play --size``: the effects draw a larger framebuffer, nothing is scaled."""
    demo = load_demo(script)
    assert export.render(demo, tmp_path / "f", fps=8, start=0.5, end=0.75, size=(96, 40), scale=2, progress=None) == 2
    pixels, _ = pngio.read_indexed(tmp_path / "f" / "frame_000001.png")
    fb = Framebuffer(96, 40)
    Runner(at_size(demo, (96, 40))).render(0.5 + 1 / 8, fb)
    assert pixels.shape == (80, 192) and np.array_equal(pixels, np.repeat(np.repeat(fb.pixels, 2, 0), 2, 1))
    small = Framebuffer(32, 20)
    Runner(demo).render(0.5 + 1 / 8, small)
    assert not np.array_equal(fb.pixels, np.repeat(np.repeat(small.pixels, 2, 0), 3, 1))  # drawn, not enlarged


def test_scale_nearest_samples_pixel_centres():
    src = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert np.array_equal(export.scale_nearest(src, 8, 6), np.repeat(np.repeat(src, 2, 0), 2, 1))
    assert np.array_equal(export.scale_nearest(src, 2, 3), src[:, [1, 3]])
    assert export.scale_nearest(src, 4, 3) is src


def test_scaling_colours_equals_looking_up_scaled_indices():
    """Video scales after the palette lookup: it must give the pixels PNG output scales to."""
    rng = np.random.default_rng(5)
    pixels = rng.integers(0, 256, (200, 320), dtype=np.uint8)
    palette = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    for w, h in [(1920, 1080), (333, 201), (100, 64)]:
        assert np.array_equal(export.scale_nearest(palette[pixels], w, h), palette[export.scale_nearest(pixels, w, h)])


def test_frame_count_covers_the_range_at_the_rate():
    assert export.frame_count(0, 2, 60) == 120
    assert export.frame_count(0.5, 1.0, 8) == 4
    assert export.frame_count(0, 0.01, 60) == 1
    assert export.frame_count(1, 1, 60) == 0


def test_outputs_never_replace_inputs_or_foreign_folders(script, tmp_path):
    demo = load_demo(script)
    with pytest.raises(UsageError, match="input"):
        export.render(demo, script, progress=None)
    with pytest.raises(UsageError, match="input"):
        export.render(demo, tmp_path / "song.wav", progress=None)
    with pytest.raises(UsageError, match="not empty"):
        export.render(demo, tmp_path, progress=None)  # the script's own folder
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(UsageError, match="is a file"):
        export.render(demo, tmp_path / "notes.txt", progress=None)
    assert script.read_text().startswith("screen")


def test_an_earlier_render_folder_is_replaced_whole_only_with_force(script, tmp_path):
    demo = load_demo(script)
    export.render(demo, tmp_path / "f", fps=10, progress=None)
    with pytest.raises(UsageError, match="--force"):
        export.render(demo, tmp_path / "f", fps=10, end=0.5, progress=None)
    assert len(frames_of(tmp_path / "f")) == 20
    export.render(demo, tmp_path / "f", fps=10, end=0.5, force=True, progress=None)
    assert len(frames_of(tmp_path / "f")) == 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.yaml", "f", "song.wav"]  # no temporary left


def test_an_empty_range_is_a_usage_error(script, tmp_path):
    with pytest.raises(UsageError, match="nothing to render"):
        export.render(load_demo(script), tmp_path / "f", start=2.0, end=1.0, progress=None)


def probe(path: Path) -> str:
    proc = subprocess.run([export.ffmpeg_exe(), "-hide_banner", "-i", str(path)], capture_output=True, text=True)
    return proc.stderr


def decode(path: Path, width: int, height: int) -> np.ndarray:
    raw = subprocess.run(
        [export.ffmpeg_exe(), "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    ).stdout
    return np.frombuffer(raw, np.uint8).reshape(-1, height, width, 3)


def test_mp4_has_the_frames_and_the_music(script, tmp_path):
    demo = load_demo(script)
    out = tmp_path / "out" / "demo.mp4"
    out.parent.mkdir()
    assert export.render(demo, out, fps=10, scale=2, progress=None) == 20
    info = probe(out)
    assert "Video: h264" in info and "64x40" in info and "Audio: aac" in info and "Duration: 00:00:02.0" in info
    video = decode(out, 64, 40)
    assert len(video) == 20
    fb = Framebuffer(32, 20)
    Runner(demo).render(1.5, fb)
    expected = np.repeat(np.repeat(fb.to_rgb(), 2, 0), 2, 1).astype(int)
    assert np.abs(video[15].astype(int) - expected).mean() < 12  # lossy, but the same picture
    assert [p.name for p in out.parent.iterdir()] == ["demo.mp4"]  # no temporary left


@pytest.mark.parametrize("suffix, codec", [(".mkv", "flac"), (".webm", "opus")])
def test_other_video_containers(script, tmp_path, suffix, codec):
    out = tmp_path / f"demo{suffix}"
    export.render(load_demo(script), out, fps=5, end=0.6, progress=None)
    info = probe(out)
    assert f"Audio: {codec}" in info and "32x20" in info


def test_an_ffmpeg_failure_is_one_error_and_leaves_nothing(script, tmp_path):
    (tmp_path / "song.wav").write_bytes(b"RIFF nonsense")
    out = tmp_path / "v" / "demo.mp4"
    out.parent.mkdir()
    with pytest.raises(InputError, match="ffmpeg failed"):
        export.render(load_demo(script), out, fps=10, progress=None)
    assert list(out.parent.iterdir()) == []


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_with_eta_only_on_a_terminal():
    clock = iter(np.arange(0, 100, 0.5))
    stream = Tty()
    bar = export.Progress(10, stream, now=lambda: float(next(clock)))
    for k in range(1, 11):
        bar.update(k)
    bar.finish()
    text = stream.getvalue()
    assert "\r" in text and "10/10" in text and "ETA 0:00" in text and "100%" in text and text.endswith("\n")
    assert "ETA 0:" in bar.line(5)
    quiet = io.StringIO()
    export.Progress(10, quiet).update(10)
    assert quiet.getvalue() == ""


def test_progress_off_a_terminal_is_a_plain_line_every_ten_seconds():
    clock = iter([0.0, 4.0, 9.0, 10.5, 10.5, 10.5, 15.0, 21.0, 21.0, 21.0])
    log = io.StringIO()
    bar = export.Progress(100, log, now=lambda: next(clock))
    for done in (10, 20, 30, 40, 50):
        bar.update(done)
    bar.finish()
    lines = log.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in log.getvalue()
    assert lines[0].startswith(" 30%") and "30/100" in lines[0] and "ETA" in lines[0]
    assert "50/100" in lines[1]


def test_render_command(script, tmp_path, capsys):
    assert main(["render", str(script), "-o", str(tmp_path / "f"), "--fps", "4", "--start", "2b", "--end", "1.5"]) == 0
    assert "wrote 2 frames" in capsys.readouterr().out
    assert main(["render", str(script), "-o", str(tmp_path / "g"), "--start", "nonsense"]) == 2
    with pytest.raises(SystemExit) as e:
        main(["render", str(script), "-o", str(tmp_path / "g"), "--size", "64by40"])
    assert e.value.code == 2
    assert main(["render", str(script), "-o", str(script)]) == 2


def test_bench_video_reports_milliseconds_per_frame():
    result = parts.bench_video(32, 20, frames=10)
    assert result["draw_ms"] > 0 and result["with_video_ms"] > 0
    assert result["added_ms"] == pytest.approx(result["with_video_ms"] - result["draw_ms"])


def test_the_music_starts_at_the_render_start(tmp_path):
    rate = 22050
    t = np.arange(3 * rate) / rate
    tone = np.where(t >= 1.0, np.sin(2 * np.pi * 440 * t) * 8000, 0).astype("<i2")  # silent for 1 s
    with wave.open(str(tmp_path / "song.wav"), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(tone.tobytes())
    script = tmp_path / "demo.yaml"
    script.write_text(SCRIPT.replace("MUSIC", "music: song.wav"))
    loud = []
    for start in (0.0, 1.0):
        out = tmp_path / f"from{start}.mkv"
        export.render(load_demo(script), out, fps=10, start=start, end=start + 0.5, progress=None)
        pcm = subprocess.run(
            [export.ffmpeg_exe(), "-v", "error", "-i", str(out), "-f", "s16le", "-ac", "1", "-"],
            capture_output=True,
            check=True,
        ).stdout
        loud.append(int(np.abs(np.frombuffer(pcm, "<i2")[:4000]).max()))
    assert loud[0] == 0 and loud[1] > 4000
