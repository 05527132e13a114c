"""Drawing with N threads (screen bands) gives exactly the one-thread frame, for any N."""

import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_effects_3d import CASES, DEMOS, GOLDEN, digest, draw_effect

from demokit.bench import raster as bench
from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS, PhongLight, api, balance, bands, draw_triangles, kernel, threads

COUNTS = (2, 3, 7)


@pytest.fixture(autouse=True, scope="module")
def bands_for_every_batch():
    """Small test batches would be drawn on one thread; here every batch is split into bands."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(api, "MIN_TRIANGLES_THREADED", 0)
        mp.setattr(api, "MIN_AREA_THREADED", 0)
        yield


@pytest.fixture
def use_threads(monkeypatch):
    """Set the thread count for one test; the process setting is restored afterwards."""
    monkeypatch.setattr(threads, "_count", None)
    return threads.configure


def frame(draw, n: int, size=(160, 100)) -> tuple[bytes, bytes, int]:
    threads.configure(n)
    fb = Framebuffer(*size)
    fb.clear(3)
    fb.clear_z()
    drawn = draw(fb)
    return fb.pixels.tobytes(), fb.zbuf.tobytes(), drawn


@pytest.mark.parametrize("n", (1, *COUNTS))
@pytest.mark.parametrize("case", list(CASES), ids=lambda c: "-".join(c))
def test_golden_frames_for_any_thread_count(case, n, use_threads):
    use_threads(n)
    cls, params = CASES[case]
    fb = Framebuffer(160, 100)
    fb.clear(3)
    assert digest(draw_effect(cls, params, fb=fb, base_dir=DEMOS, size=(160, 100), t=2.5)[1]) == GOLDEN[case]


@pytest.mark.parametrize("shading", SHADINGS)
def test_bench_scene_every_shading_identical(shading, use_threads):
    sc = bench.scene(320, 200)
    kw = sc.kwargs(shading)

    def draw(fb):
        from demokit.raster import draw_mesh

        return draw_mesh(fb, sc.xyz, sc.tris, shading, sc.proj, **kw)

    one = frame(draw, 1, (320, 200))
    assert one[2] > 320 * 200, "the scene covers the screen about twice"
    for n in COUNTS:
        assert frame(draw, n, (320, 200)) == one, f"{n} threads"


def test_ludwig_frame_identical(shared_data, use_threads):
    """The real 1998 bust, textured Gouraud through the whole engine pipeline."""
    from demokit.bench import llvmpipe as bench_llvmpipe

    folder = shared_data / "pcu_199809"
    if not (folder / "derived" / "LUDWIG.ASC").is_file():
        pytest.skip(f"no derived/LUDWIG.ASC in {folder}")
    renderer = bench_llvmpipe.ludwig_drawer(folder)

    def draw(fb):
        return renderer.draw(fb, 20.0)

    one = frame(draw, 1, (320, 240))
    assert one[2] > 5000
    for n in COUNTS:
        assert frame(draw, n, (320, 240)) == one, f"{n} threads"


coord = st.floats(-30.0, 90.0, allow_nan=False)


@settings(max_examples=60, deadline=None, database=None)
@given(st.data())
def test_random_scenes_identical(data):
    """Overlapping triangles of random depth across many band boundaries, every mode and flag."""
    shading = data.draw(st.sampled_from(SHADINGS))
    nv = data.draw(st.integers(3, 24))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    xy = np.stack([rng.uniform(-10, 74, nv), rng.uniform(-10, 58, nv)], axis=1)
    if data.draw(st.booleans()):
        xy = np.round(xy * 2) / 2  # vertices and edges on pixel centres and band bounds
    chosen = data.draw(st.lists(st.tuples(coord, coord), max_size=3))  # exact values: edges on row centres
    xy[: len(chosen)] = np.array(chosen).reshape(-1, 2)
    tris = rng.integers(0, nv, (data.draw(st.integers(1, 40)), 3))
    levels = data.draw(st.integers(1, 64))
    kw = dict(
        color=rng.integers(0, 256, len(tris)).astype(np.uint8),
        intensity=rng.uniform(-0.2, 1.2, nv),
        uv=rng.uniform(-300, 600, (nv, 2)),
        texture=rng.integers(0, 256, (256, 256)).astype(np.uint8),
        shade_table=rng.integers(0, 256, (levels, 256)).astype(np.uint8),
        env_uv=rng.uniform(0, 256, (nv, 2)),
        env_map=rng.integers(0, levels, (256, 256)).astype(np.uint8),
        normals=rng.normal(size=(nv, 3)),
        phong=PhongLight((0.3, 0.4, -1.0), (0.1, 0.2, -1.0)),
        ztest=data.draw(st.booleans()),
        zwrite=data.draw(st.booleans()),
        cull=data.draw(st.booleans()),
        span=data.draw(st.sampled_from([1, 5, 16])),
    )
    if shading == "envmap":
        del kw["uv"], kw["texture"]
    inv_z = rng.uniform(0.01, 2.0, nv)

    def draw(fb):
        return draw_triangles(fb, xy, inv_z, tris, shading, **kw)

    try:
        one = frame(draw, 1, (64, 48))
        for n in COUNTS:
            assert frame(draw, n, (64, 48)) == one, f"{shading}, {n} threads"
    finally:
        threads._count = None


def test_bands_cover_the_spanned_rows_once():
    xy = np.array([[0.0, 13.2], [5.0, np.nan], [1.0, 40.7], [2.0, np.inf]])
    assert balance.rows_spanned(xy, 48) == (13, 42)  # a triangle with a non-finite vertex never draws
    assert balance.rows_spanned(np.array([[0.0, -5.0], [0.0, 20.0]]), 48) == (0, 21)
    assert balance.rows_spanned(np.array([[0.0, -5.0], [0.0, 90.0]]), 48) == (0, 48)
    assert balance.rows_spanned(np.full((2, 2), np.nan), 48) == (0, 0)
    assert balance.rows_spanned(np.array([[0.0, 1e300], [0.0, -1e300]]), 48) == (0, 48)  # no integer overflow
    assert balance.rows_spanned(np.array([[0.0, 1e300]]), 48) == (48, 48)


def test_bands_share_the_estimated_work_not_the_rows():
    no = np.zeros((0, 3), dtype=np.int64)
    assert balance.cuts(np.zeros((0, 2)), no, 0, 21, 3, 64, False).tolist() == [0, 7, 14, 21]  # nothing: equal
    assert balance.cuts(np.zeros((0, 2)), no, 5, 6, 3, 64, False).tolist() == [5, 5, 6, 6]
    assert balance.cuts(np.zeros((0, 2)), no, 5, 6, 3, 64, True).tolist() == [5, 6, 6, 6]  # one row to clear
    # 40 small triangles in rows 10..30 and one in rows 300..310 of 480: the work is at the top.
    xy = np.array([[x, y] for k in range(40) for x, y in ((k, 10.0 + k / 2), (k + 3, 12.0 + k / 2), (k, 14.0 + k / 2))])
    xy = np.vstack([xy, [[0.0, 300.0], [9.0, 305.0], [0.0, 310.0]], [[np.nan, 5.0], [1.0, 470.0], [2.0, 470.0]]])
    tris = np.arange(len(xy), dtype=np.int64).reshape(-1, 3)
    cuts = balance.cuts(xy, tris, 0, 480, 4, 640, False)
    assert cuts[0] == 0 and cuts[-1] == 480 and np.all(np.diff(cuts) >= 0)
    assert 10 < cuts[1] < cuts[2] < cuts[3] <= 311  # a NaN vertex's triangle costs nothing
    cleared = balance.cuts(xy, tris, 0, 480, 4, 640, True)  # clearing costs every row something
    assert cleared[3] > cuts[3] and cleared[2] >= cuts[2]


@pytest.mark.parametrize("shading", ["texture_gouraud", "phong", "flat"])
def test_any_cut_into_bands_draws_the_same_frame(shading, use_threads):
    """The kernel on its own, told arbitrary bands (empty ones, repeats, one row each),
    on one thread and on three: the one-band frame every time."""
    sc = bench.scene(96, 64)
    kw = sc.kwargs(shading)
    fb = Framebuffer(96, 64)
    captured = {}

    def capture(fb_, plan, xy, inv_z, tris, b, ztest, zwrite, cull, span, cuts):
        captured["args"] = (xy, inv_z, tris, b.colors, b.attr, b.tex, b.env, b.table, b.light, b.spec, bool(cull), span)
        captured["kernel"] = kernel.compiled(b.mode, b.textured, bool(ztest), bool(zwrite))
        return 0

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(api, "_raster", capture)
        from demokit.raster import draw_mesh

        draw_mesh(fb, sc.xyz, sc.tris, shading, sc.proj, **kw)
    draw = captured["kernel"]

    def run(cuts, n):
        pixels, zbuf = np.zeros((64, 96), np.uint8), np.full((64, 96), 7.0, np.float32)
        cuts = np.array(cuts, dtype=np.int64)
        count = bands.run(lambda claim: int(draw(pixels, zbuf, *captured["args"], cuts, claim, (5, True))), n)
        return pixels.tobytes(), zbuf.tobytes(), count

    one = run([0, 64], 1)
    rng = np.random.default_rng(3)
    for cuts in ([0, 0, 1, 1, 2, 33, 33, 64, 64], list(range(65)), [0, *sorted(rng.integers(0, 65, 9)), 64]):
        for n in (1, 3):
            assert run(cuts, n) == one, (cuts, n)


def test_tall_frames_get_more_bands_a_multiple_of_the_threads():
    assert balance.count(480, 2) == 4 and balance.count(720, 2) == 4
    assert balance.count(1080, 2) == 6 and balance.count(2160, 2) == 12
    assert balance.count(2160, 3) == 12 and balance.count(0, 3) == 6


def claiming(bounds, on_band=None):
    """A draw as the kernels do it: claim bands from the batch's counter until none is left."""
    lock = threading.Lock()

    def draw(claim):
        drawn = 0
        while True:
            with lock:
                k = int(claim[0])
                claim[0] = k + 1
            if k >= len(bounds) - 1:
                return drawn
            rows = (bounds[k], bounds[k + 1])
            if on_band is not None:
                on_band(rows)
            drawn += rows[1] - rows[0]

    return draw


def test_pool_runs_the_draw_on_each_thread_once_and_sums():
    seen, threads_seen, lock = [], set(), threading.Lock()

    def note(rows):
        with lock:
            seen.append(rows)
            threads_seen.add(threading.get_ident())

    bounds = list(range(0, 100, 7)) + [100]
    assert bands.run(claiming(bounds, note), 3) == 100
    assert sorted(seen) == list(zip(bounds[:-1], bounds[1:], strict=True))
    assert 1 <= len(threads_seen) <= 3


def test_pool_reraises_a_band_error():
    def fail(rows):
        if rows[0] == 10:
            raise RuntimeError("band 10 failed")

    with pytest.raises(RuntimeError, match="band 10 failed"):
        bands.run(claiming([0, 10, 20, 30], fail), 2)


def test_the_kernels_band_counter_loses_no_claim_between_threads():
    """fetch_add is one atomic step: four threads bumping one slot 200,000 times each."""
    import numba

    from demokit.raster.atomic import fetch_add

    @numba.njit(nogil=True)
    def bump(counter, n):
        for _ in range(n):
            fetch_add(counter, 0, 1)

    counter = np.zeros(1, dtype=np.int64)
    bump(counter, 1)
    workers = [threading.Thread(target=bump, args=(counter, 200_000)) for _ in range(4)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert counter[0] == 1 + 4 * 200_000


def test_thread_count_from_environment(monkeypatch):
    monkeypatch.setattr(threads, "_count", None)
    monkeypatch.setenv("DEMOKIT_THREADS", "3")
    assert threads.count() == 3
    monkeypatch.setenv("DEMOKIT_THREADS", "zero")
    with pytest.raises(ValueError, match="DEMOKIT_THREADS 'zero': expected a whole number of threads from 1 to 256"):
        threads.configure(None)
    monkeypatch.delenv("DEMOKIT_THREADS")
    assert threads.configure(None) >= 1


@pytest.mark.parametrize("command", ["play", "render -o x.mp4", "scene x.asc", "bench"])
def test_every_drawing_command_takes_threads(command, monkeypatch, capsys):
    from demokit.cli import main

    monkeypatch.setattr(threads, "_count", None)
    with pytest.raises(SystemExit) as e:
        main([*command.split(), "--threads", "0"])
    assert e.value.code == 2
    assert "--threads '0': expected a whole number of threads from 1 to 256" in capsys.readouterr().err


def test_threads_option_and_variable_reach_the_rasterizer(monkeypatch, capsys):
    from demokit.cli import main

    monkeypatch.setattr(threads, "_count", None)
    args = ["bench", "--size", "64x48", "--shading", "flat", "--runs", "1", "--json"]
    assert main([*args, "--threads", "3"]) == 0 and threads.count() == 3
    monkeypatch.setenv("DEMOKIT_THREADS", "5")
    assert main(args) == 0 and threads.count() == 5
    monkeypatch.setenv("DEMOKIT_THREADS", "many")
    capsys.readouterr()
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2 and "DEMOKIT_THREADS 'many'" in capsys.readouterr().err


def test_play_size_draws_frames_at_that_size_and_keeps_it_on_reload(write_script):
    """``demokit play --size``: the player's framebuffer, so every effect, is that size."""
    from test_player import with_bar

    from demokit.player import Player
    from demokit.player.clock import FixedClock
    from demokit.script import at_size, load_demo

    path = write_script(with_bar())
    p = Player(
        at_size(load_demo(path), (128, 72)),
        clock_for=lambda d, t: FixedClock(30.0, t),
        load=lambda path: at_size(load_demo(path), (128, 72)),
        watch_interval=0,
        log=lambda line: None,
    )
    p.step()
    assert p.fb.pixels.shape == (72, 128)
    assert p.reload() and p.fb.pixels.shape == (72, 128)


def test_llvmpipe_comparison_draws_the_same_picture(shared_data):
    """The benchmark is fair: llvmpipe covers the same pixels of the same LUDWIG frame."""
    from demokit.bench import llvmpipe as bench_llvmpipe

    folder = shared_data / "pcu_199809"
    if not (folder / "derived" / "LUDWIG.ASC").is_file():
        pytest.skip(f"no derived/LUDWIG.ASC in {folder}")
    pytest.importorskip("moderngl", reason="moderngl not installed (pip install 'demokit[bench]')")
    renderer = bench_llvmpipe.ludwig_drawer(folder)
    try:
        gl = bench_llvmpipe.LlvmpipeScene(renderer, 160, 120)
    except Exception as e:  # no EGL or no Mesa driver on this machine
        pytest.skip(f"no headless OpenGL through EGL: {e}")
    try:
        gl.draw(bench_llvmpipe.FRAME)
        theirs = gl.picture().any(axis=2)
    finally:
        gl.release()
    fb = Framebuffer(160, 120)
    renderer.install_palette(fb)
    renderer.draw(fb, bench_llvmpipe.FRAME)
    ours = fb.pixels != renderer.materials.background
    assert 0.2 < ours.mean() < 0.8
    assert (ours == theirs).mean() > 0.99


def test_automatic_mode_draws_on_one_thread_while_every_core_is_busy(monkeypatch):
    monkeypatch.setattr(threads, "_count", None)
    monkeypatch.delenv("DEMOKIT_THREADS", raising=False)
    monkeypatch.setattr(threads, "cores", lambda: 4)
    monkeypatch.setattr(threads, "_checked", -threads.LOAD_CHECK)
    load = [6.5]  # over 1.5 x 4 cores
    monkeypatch.setattr(threads.os, "getloadavg", lambda: (load[0], 0.0, 0.0))
    assert threads.count() == 4 and threads.now() == 1
    load[0] = 5.5  # our own 4 threads and an encoder
    monkeypatch.setattr(threads, "_checked", -threads.LOAD_CHECK)
    assert threads.now() == 4
    load[0] = 9.0
    threads.configure(3)  # asked for: used whatever the load
    assert threads.now() == 3
    monkeypatch.setenv("DEMOKIT_THREADS", "2")
    threads.configure(None)
    assert threads.now() == 2


def test_pool_works_after_its_helpers_went_to_sleep():
    """Past the busy wait, helpers sleep; the next batch wakes one and it draws."""
    import time

    pool = bands.BandPool()
    for _ in range(3):
        joined = threading.Event()

        def draw(claim, joined=joined):
            if threading.current_thread() is threading.main_thread():
                assert joined.wait(10), "no helper joined"  # the caller holds on until one does
            else:
                joined.set()
            return 5

        assert pool.run(draw, 3) in (10, 15)
        time.sleep(3 * bands.SPIN_SECONDS)  # every helper past its busy wait, asleep


def test_pool_without_busy_waits(monkeypatch):
    """Where the time-stamp counter does not run, nothing spins and batches still finish."""
    from demokit.raster import spin

    monkeypatch.setattr(spin, "ticks_for", lambda seconds: 0)
    pool = bands.BandPool()
    for _ in range(5):
        assert pool.run(claiming([0, 3, 9, 10, 30]), 2) == 30


def test_wait_change_sees_another_threads_store_and_times_out_otherwise():
    import time

    from demokit.raster import spin

    flags = spin.new_flags(2)
    assert spin.wait_change(flags, 0, 0, spin.ticks_for(0.002)) == 0  # nobody stores: gives up
    threading.Timer(0.01, lambda: flags.__setitem__(1, 7)).start()
    t0 = time.perf_counter()
    assert spin.wait_change(flags, 1, 0, spin.ticks_for(5.0)) == 7
    assert time.perf_counter() - t0 < 4.0
    started = spin.new_flags(1)
    assert spin.park(flags, 0, 3, flags, 1, 7, started, 0) == 7 and flags[0] == 3  # marks, then waits


def test_a_parked_helper_leaves_its_wait_only_once_the_batch_has_started():
    """After the batch is posted, a helper waits (outside the GIL) until the caller's draw
    has claimed its first band, i.e. released the GIL; then taking the GIL costs no sleep."""
    from demokit.raster import spin

    posted, started = spin.new_flags(1), spin.new_flags(1)
    threading.Timer(0.01, lambda: posted.__setitem__(0, 1)).start()
    threading.Timer(0.05, lambda: started.__setitem__(0, 1)).start()
    assert spin.park(spin.new_flags(1), 0, 0, posted, 0, 0, started, spin.ticks_for(5.0)) == 1
    assert started[0] == 1


def test_a_helper_that_comes_after_the_batch_ended_draws_nothing():
    """The band counter is the pool's: once the caller's draw has returned and the batch is
    closed, a late helper must not draw, or it would claim the next batch's bands."""
    calls = []
    pool = bands.BandPool()
    assert pool.run(claiming([0, 4, 8]), 1) == 8
    job = bands._Job(lambda claim: calls.append(int(claim[0])) or 1, pool._claim, 1, pool._job_lock, pool._idle)
    job.closed = True
    assert not job.seat(0)
    job.work()
    assert calls == [] and job.result() == 0


def test_rest_sends_the_helpers_to_sleep_and_the_next_batch_wakes_them():
    pool = bands.BandPool()
    assert pool.run(claiming([0, 5, 10, 15, 20]), 2) == 20
    pool.rest()
    for _ in range(200):  # the helper leaves its busy wait and sleeps
        with pool._lock:
            if pool._sleepers == 1:
                break
        threading.Event().wait(0.005)
    assert pool._sleepers == 1
    assert pool.run(claiming([0, 5, 10, 15, 20]), 2) == 20


def test_local_workers_share_the_cores_unless_a_count_is_asked_for(monkeypatch):
    monkeypatch.setattr(threads, "_count", None)
    monkeypatch.delenv("DEMOKIT_THREADS", raising=False)
    monkeypatch.setattr(threads, "cores", lambda: 8)
    assert [threads.per_process(n) for n in (1, 2, 3, 16)] == [8, 4, 2, 1]
    threads.configure(3)
    assert threads.per_process(2) == 3
