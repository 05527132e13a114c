"""`render --jobs/--scheduler`: frames drawn on a Dask cluster are exactly the serial frames,
even when a worker dies part-way; the demo's files (plugins included) travel to the workers."""

import os
import signal
from pathlib import Path

import numpy as np
import pytest
from sound import write_tone
from test_export import SCRIPT as EXPORT_SCRIPT
from test_export import decode

from demokit import export
from demokit.cli import main
from demokit.farm import chunks
from demokit.script import load_demo

distributed = pytest.importorskip("distributed")

#: Every test here starts a Dask cluster of worker processes (seconds each): not the quick loop.
pytestmark = pytest.mark.slow

#: An effect from the script's plugins/ folder, so the workers need the shipped plugin; it
#: sleeps a little per frame so that a render lasts long enough to lose a worker in it.
SLOW_PLUGIN = '''
import time

import numpy as np
from demokit import Effect, hookimpl


class Stripes(Effect):
    """Moving stripes, a few milliseconds a frame."""

    name = "stripes"

    def draw(self, frame):
        time.sleep(0.01)
        h, w = frame.fb.pixels.shape
        frame.fb.pixels[:] = (np.arange(w)[None, :] + np.arange(h)[:, None] + int(frame.t * 97)) % 200


@hookimpl
def register_effects(register):
    register(Stripes)
'''

#: The renderer tests' screen, tempo and palette, at 48x30, with the plugin's clip on top.
SCRIPT = EXPORT_SCRIPT.split("clips:")[0].replace("MUSIC", "music: song.wav").replace("32x20", "48x30") + (
    "clips:\n"
    "  - {effect: plasma, name: sky, start: 0, end: 4, params: {speed: 2}}\n"
    "  - {effect: stripes, name: lines, start: 1, end: 4, layer: 1}\n"
)


@pytest.fixture
def script(tmp_path):
    folder = tmp_path / "demo"
    (folder / "plugins").mkdir(parents=True)
    (folder / "plugins" / "stripes.py").write_text(SLOW_PLUGIN)
    write_tone(folder / "song.wav", seconds=5.0)
    (folder / "demo.yaml").write_text(SCRIPT)
    return folder / "demo.yaml"


@pytest.fixture(scope="module")
def workers_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("workers")


@pytest.fixture(scope="module")
def cluster(workers_dir):
    """Two single-threaded worker processes, restarted by their nannies when killed, with
    their Dask directories in a folder of their own."""
    import logging

    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        dashboard_address=":0",
        silence_logs=logging.CRITICAL,
        local_directory=workers_dir,
    ) as c:
        yield c


def frame_bytes(folder):
    return [(p.name, p.read_bytes()) for p in sorted(folder.iterdir())]


def test_two_workers_render_exactly_the_serial_png_frames(script, tmp_path, cluster):
    serial, farmed = tmp_path / "serial", tmp_path / "farmed"
    n = export.render(load_demo(script), serial, fps=30, size=(96, 60), progress=None)
    assert n == 120 and n > 2 * chunks.CHUNK_FRAMES  # several chunks, on both workers
    assert (
        export.render(
            load_demo(script), farmed, fps=30, size=(96, 60), scheduler=cluster.scheduler_address, progress=None
        )
        == n
    )
    assert frame_bytes(farmed) == frame_bytes(serial)


def test_a_farmed_video_decodes_to_the_serial_frames(script, tmp_path, cluster):
    serial, farmed = tmp_path / "serial.mp4", tmp_path / "farmed.mp4"
    export.render(load_demo(script), serial, fps=30, start=0.5, end=2.5, progress=None)
    export.render(
        load_demo(script), farmed, fps=30, start=0.5, end=2.5, scheduler=cluster.scheduler_address, progress=None
    )
    a, b = decode(serial, 48, 30), decode(farmed, 48, 30)
    assert len(a) == 60 and np.array_equal(a, b)


class KillsAWorker:
    """A progress stream (a 'terminal') that kills one worker process at its first redraw."""

    def __init__(self, pids):
        self.pids, self.killed_at = pids, None

    def isatty(self):
        return True

    def write(self, text):
        if self.killed_at is None and "/" in text:
            self.killed_at = text.strip()
            os.kill(self.pids[0], signal.SIGKILL)

    def flush(self):
        pass


def test_a_worker_killed_mid_render_still_gives_every_frame(script, tmp_path, cluster, workers_dir):
    serial, farmed = tmp_path / "serial", tmp_path / "farmed"
    n = export.render(load_demo(script), serial, fps=30, progress=None)
    with distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
    assert len(pids) == 2
    stream = KillsAWorker(pids)
    export.render(load_demo(script), farmed, fps=30, scheduler=cluster.scheduler_address, progress=stream)
    done = int(stream.killed_at.split("|")[2].split("/")[0])
    assert 0 < done < n  # the worker died while frames were still being drawn
    with pytest.raises(ProcessLookupError):
        os.kill(pids[0], 0)
    assert frame_bytes(farmed) == frame_bytes(serial)
    assert_only_live_workers_hold_a_copy_of_the_demo(cluster, workers_dir)


def assert_only_live_workers_hold_a_copy_of_the_demo(cluster, workers_dir):
    """A worker unpacks the demo inside its Dask directory, so a killed worker's copy goes
    when its nanny starts the next worker, instead of piling up in the temp folder."""
    from demokit.farm import worker

    with distributed.Client(cluster) as client:
        client.wait_for_workers(2, timeout=60)
        live = client.run(lambda dask_worker: (dask_worker.local_directory, list(worker._unpacked)))
    for local, unpacked in live.values():
        assert all(Path(local) in Path(u).parents for u in unpacked)
    copies = {p for p in workers_dir.rglob("demokit-farm-*") if p.is_dir()}
    assert copies and all(any(Path(local) in c.parents for local, _ in live.values()) for c in copies)


def test_jobs_starts_a_local_cluster_from_the_command_line(script, tmp_path, capsys):
    out = tmp_path / "frames"
    assert main(["render", str(script), "-o", str(out), "--fps", "10", "--end", "2", "--jobs", "2"]) == 0
    assert "wrote 20 frames" in capsys.readouterr().out
    serial = tmp_path / "serial"
    export.render(load_demo(script), serial, fps=10, end=2, progress=None)
    assert frame_bytes(out) == frame_bytes(serial)


#: An effect that reports bad input about the script once it is a second in, as a plugin may.
COMPLAINING_PLUGIN = """
from pathlib import Path
from demokit import Effect, hookimpl
from demokit.errors import InputError


class Complains(Effect):
    \"\"\"Refuses to draw past one second.\"\"\"
    name = "complains"
    def draw(self, frame):
        if frame.t >= 1.0:
            raise InputError("no frames past one second", Path(__file__).parent.parent / "demo.yaml", 7)

@hookimpl
def register_effects(register):
    register(Complains)
"""


def test_an_input_error_on_a_worker_names_the_users_file(script, tmp_path, cluster, capsys):
    (script.parent / "plugins" / "complains.py").write_text(COMPLAINING_PLUGIN)
    script.write_text(script.read_text().replace("effect: stripes", "effect: complains"))
    out = tmp_path / "frames"
    assert main(["render", str(script), "-o", str(out), "--fps", "10", "--scheduler", cluster.scheduler_address]) == 1
    assert capsys.readouterr().err.strip() == f"{script}:7: no frames past one second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]


def test_a_bad_jobs_value_is_a_usage_error(script, tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["render", str(script), "-o", str(tmp_path / "f"), "--jobs", "0"])
    assert e.value.code == 2
    assert main(["render", str(script), "-o", str(tmp_path / "f"), "--jobs", "2", "--scheduler", "tcp://x:1"]) == 2


def test_an_unreachable_scheduler_is_one_usage_error(script, tmp_path, capsys):
    out = tmp_path / "f"
    assert main(["render", str(script), "-o", str(out), "--scheduler", "tcp://127.0.0.1:9", "--end", "1"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]


def test_chunks_cover_every_frame_once_in_order():
    assert chunks.chunk_ranges(65, 30) == [(0, 30), (30, 30), (60, 5)]
    assert chunks.chunk_ranges(0, 30) == []
    with pytest.raises(ValueError):
        chunks.chunk_ranges(10, 0)


def test_a_frame_travels_compressed_and_comes_back_exactly():
    from demokit.farm import wire

    rng = np.random.default_rng(7)
    flat = np.full((1080, 1920), 17, dtype=np.uint8)
    flat[400:700, 600:1300] = rng.integers(0, 256, (300, 700), dtype=np.uint8)
    noise = rng.integers(0, 256, (30, 48), dtype=np.uint8)
    for frame in (flat, noise, np.zeros((0, 5), np.uint8)):
        data = wire.pack(frame)
        back = wire.unpack(data, frame.shape)
        assert back.dtype == np.uint8 and np.array_equal(back, frame) and back.flags.writeable
    assert len(wire.pack(flat)) < flat.size // 8  # a mostly flat 1080p frame: far smaller than 2 MB
    with pytest.raises(ValueError, match="expected 48x31"):
        wire.unpack(wire.pack(noise), (31, 48))
    with pytest.raises(ValueError, match="not LZ4 data"):
        wire.unpack(b"\x00\x00\x10\x00garbage", (30, 48))
