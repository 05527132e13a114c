"""Property-based fuzzing of the kernels with numba bounds checking on, in a subprocess.

NaN, inf, ±1e9, zero-area, needle and off-screen triangles with garbage attributes: no
exception, nothing written outside the arrays (guard rows around the framebuffer stay
intact, and NUMBA_BOUNDSCHECK=1 turns any bad index into an IndexError), and degenerate
triangles draw nothing.
"""

import os
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent(
    """
    import numpy as np
    from hypothesis import given, settings, strategies as st
    from demokit.framebuffer import Framebuffer
    from demokit.raster import SHADINGS, PhongLight, Projection, draw_mesh, draw_triangles

    W, H = 40, 30
    SPECIAL = [np.nan, np.inf, -np.inf, 1e9, -1e9, 0.0, 1e-30, -1e-30, 0.5, 20.5, 1e300, -1e300, 2.0**24]
    num = st.one_of(st.floats(-60, 100), st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))

    def guarded():
        fb = Framebuffer(W, H)
        big_p = np.full((H + 2, W), 77, dtype=np.uint8)
        big_z = np.full((H + 2, W), -7.0, dtype=np.float32)
        fb.pixels, fb.zbuf = big_p[1:-1], big_z[1:-1]
        fb.pixels[:] = 0
        fb.zbuf[:] = 0
        return fb, big_p, big_z

    def intact(big_p, big_z):
        return (big_p[[0, -1]] == 77).all() and (big_z[[0, -1]] == -7.0).all()

    def attributes(data, nv, shading):
        arr = lambda *shape: np.array(data.draw(st.lists(num, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))).reshape(shape)
        levels = data.draw(st.integers(1, 70))
        kw = dict(color=data.draw(st.integers(0, 255)), intensity=arr(nv), uv=arr(nv, 2),
                  texture=np.arange(65536, dtype=np.uint32).reshape(256, 256).astype(np.uint8),
                  shade_table=np.full((levels, 256), 5, dtype=np.uint8), env_uv=arr(nv, 2),
                  env_map=np.full((256, 256), 255, dtype=np.uint8), normals=arr(nv, 3),
                  phong=PhongLight((0.0, 0.3, -1.0), (0.0, 0.1, -1.0), 0.2, 0.9, 0.9, 40.0))
        if shading == "envmap" or (shading in ("phong_env", "phong") and data.draw(st.booleans())):
            kw.pop("uv"), kw.pop("texture")
        return kw

    def flags(data):
        return dict(ztest=data.draw(st.booleans()), zwrite=data.draw(st.booleans()),
                    cull=data.draw(st.booleans()), span=data.draw(st.sampled_from([1, 3, 8, 16])))

    @settings(max_examples=400, deadline=None, database=None)
    @given(st.data())
    def fuzz_triangles(data):
        nv = data.draw(st.integers(3, 9))
        xy = np.array(data.draw(st.lists(num, min_size=2 * nv, max_size=2 * nv))).reshape(nv, 2)
        inv_z = np.array(data.draw(st.lists(num, min_size=nv, max_size=nv)))
        tris = np.array(data.draw(st.lists(st.lists(st.integers(0, nv - 1), min_size=3, max_size=3), min_size=1, max_size=6)))
        shading = data.draw(st.sampled_from(SHADINGS))
        fb, big_p, big_z = guarded()
        n = draw_triangles(fb, xy, inv_z, tris, shading, **attributes(data, nv, shading), **flags(data))
        assert 0 <= n <= W * H * len(tris)
        assert intact(big_p, big_z)

    @settings(max_examples=200, deadline=None, database=None)
    @given(st.data())
    def fuzz_degenerate(data):
        p = np.array([data.draw(st.floats(-50, 90)), data.draw(st.floats(-50, 90))])
        d = np.array([data.draw(st.integers(-400, 400)), data.draw(st.integers(-400, 400))]) / 16.0
        ks = data.draw(st.lists(st.integers(-3, 3), min_size=3, max_size=3))
        p = np.round(p * 16) / 16
        xy = np.array([p + k * d for k in ks])  # collinear on the 1/16 grid, or repeated points
        shading = data.draw(st.sampled_from(SHADINGS))
        fb, big_p, big_z = guarded()
        n = draw_triangles(fb, xy, np.full(3, 0.5), [[0, 1, 2]], shading, **attributes(data, 3, shading), **flags(data))
        assert n == 0 and not fb.pixels.any() and intact(big_p, big_z)

    @settings(max_examples=300, deadline=None, database=None)
    @given(st.data())
    def fuzz_mesh(data):
        nv = data.draw(st.integers(3, 9))
        xyz = np.array(data.draw(st.lists(num, min_size=3 * nv, max_size=3 * nv))).reshape(nv, 3)
        tris = np.array(data.draw(st.lists(st.lists(st.integers(0, nv - 1), min_size=3, max_size=3), min_size=1, max_size=6)))
        shading = data.draw(st.sampled_from(SHADINGS))
        f = data.draw(st.sampled_from([1.0, 40.0, 1e6, -30.0]))
        proj = Projection(f, abs(f), 20.0, 15.0, near=data.draw(st.sampled_from([1e-6, 0.1, 5.0])), far=1e9)
        fb, big_p, big_z = guarded()
        n = draw_mesh(fb, xyz, tris, shading, proj, **attributes(data, nv, shading), **flags(data))
        assert n >= 0 and intact(big_p, big_z)

    fuzz_triangles()
    fuzz_degenerate()
    fuzz_mesh()
    print("fuzzed ok")
    """
)


@pytest.mark.slow
def test_fuzz_under_numba_boundscheck(tmp_path):
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "numba-boundscheck"))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-5000:]
    assert "fuzzed ok" in out.stdout
