"""Rocket interpolation is GNU Rocket's: checked against its C library, compiled from source.

``../shared/vendor/rocket/lib/track.c`` is built with ``cc`` into a shared library in a
temporary folder and called through ctypes on random keys and fractional rows; demokit's
Rocket tracks must give the same doubles (bit for bit, stricter than float32 precision).
"""

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from demokit.sync.params import rocket_track

LIB = Path(__file__).resolve().parents[1].parent / "shared" / "vendor" / "rocket" / "lib"


class TrackKey(ctypes.Structure):
    _fields_ = [("row", ctypes.c_int), ("value", ctypes.c_float), ("type", ctypes.c_int)]


class SyncTrack(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("keys", ctypes.POINTER(TrackKey)), ("num_keys", ctypes.c_int)]


@pytest.fixture(scope="module")
def rocket_c(tmp_path_factory):
    if not (LIB / "track.c").is_file():
        pytest.skip(f"GNU Rocket's sources are not at {LIB}")
    cc = shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler (cc) to build GNU Rocket's track.c")
    out = tmp_path_factory.mktemp("rocket") / "librockettrack.so"
    subprocess.run([cc, "-shared", "-fPIC", "-O1", "-o", str(out), str(LIB / "track.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    lib.sync_get_val.restype = ctypes.c_double
    lib.sync_get_val.argtypes = [ctypes.POINTER(SyncTrack), ctypes.c_double]
    return lib


def c_value(lib, keys, row):
    array = (TrackKey * len(keys))(*[TrackKey(r, v, k) for r, v, k in keys])
    track = SyncTrack(b"t", array, len(keys))
    return lib.sync_get_val(ctypes.byref(track), row)


@pytest.mark.parametrize("seed", range(8))
def test_random_tracks_match_the_c_library(rocket_c, seed):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, 40))
    rows = np.sort(rng.choice(2000, size=count, replace=False))
    keys = [(int(r), float(np.float32(rng.normal() * 100)), int(rng.integers(0, 4))) for r in rows]
    track = rocket_track(keys)
    probes = np.concatenate([rng.uniform(-50, 2100, 400), rows.astype(float), rows + 0.5, rows - 1e-3])
    for row in probes:
        expected = c_value(rocket_c, keys, float(row))
        assert track(float(row)) == expected, (row, keys)


def test_every_mode_on_one_segment(rocket_c):
    for kind in range(4):
        keys = [(3, 1.25, kind), (11, -7.5, 1)]
        track = rocket_track(keys)
        for row in np.linspace(0, 14, 113):
            assert track(row) == c_value(rocket_c, keys, row), (kind, row)


def test_no_keys_is_no_track():
    assert rocket_track([]) is None
