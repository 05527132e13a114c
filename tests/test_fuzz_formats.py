"""Fuzz: every real file format and the bundled scripts, mutated, give exit 0 or 1 — never a
traceback, a hang, a memory blow-up or a half-written output.

Mutations are the kinds a damaged or hand-edited file has: flipped and inserted bytes,
cut and repeated spans, numbers swapped for extreme ones (1e30, 400 digits, 2**63, nan),
4-byte words of a binary file overwritten. Most examples run in-process through the same
entry function the command line uses (``cli.main``); a few run the real CLI in a
subprocess with a timeout and a memory bound. Bounded for CI: about a minute and a half in all.
Under CI (``CI`` set) hypothesis runs a fixed sequence of examples, so a run is repeatable.
"""

import contextlib
import os
import re
import resource
import signal
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from demokit import cli
from demokit.formats import load

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
SAMPLES = {
    "asc": [DATA / "secondreality" / "TESTI.ASC", DATA / "secondreality" / "UUSALKU.ASC"],
    "vue": [DATA / "pcu_199809" / "LUDWIG.VUE"],
    "3d": [DATA / "pcu_199809" / "KUPPEL.3D", DATA / "pcu_199809" / "DING.3D"],
    "bmp": [DATA / "pcu_199809" / "TEXTURE.BMP"],
    "3ds": [DATA / "pcu_199809" / "LUDWIG.3DS", DATA / "pcu_199809" / "PCMAG.3DS"],
    "yaml": [REPO / "demos" / "default.yaml", REPO / "demos" / "classic1998.yaml"],
}
ASSETS = DATA / "pcu_199809"
#: Seconds one in-process example may take before it counts as a hang.
EXAMPLE_SECONDS = 20
#: Peak memory the fuzzing may add to the test process, and the most one CLI run may use.
EXTRA_MB, CHILD_MB = 600, 1500

NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
EXTREME_TEXT = [b"1e30", b"-1e30", b"9" * 400, b"9223372036854775808", b"nan", b"inf", b"-0", b"0", b"-1", b"1e308"]
EXTREME_WORDS = [
    struct.pack("<I", 0x7FFFFFFF),
    struct.pack("<I", 0xFFFFFFFF),
    struct.pack("<f", float("nan")),
    struct.pack("<f", 1e30),
    struct.pack("<f", float("inf")),
    b"\0\0\0\0",
]
SPECIAL = [b"\xef\xbb\xbf", b"\0", b'"', b"\r", b"\n", b"\x1a", b"{", b"[", b"&a", b"*a", b"!!float x", b": "]


def _ops(binary: bool):
    position = st.integers(0, 2**20)
    ops = [
        st.tuples(st.just("flip"), position, st.integers(1, 255)),
        st.tuples(st.just("insert"), position, st.sampled_from(SPECIAL + EXTREME_TEXT) | st.binary(max_size=8)),
        st.tuples(st.just("delete"), position, st.integers(1, 64)),
        st.tuples(st.just("repeat"), position, st.integers(1, 256)),
        st.tuples(st.just("truncate"), position, st.just(0)),
    ]
    if binary:
        ops.append(st.tuples(st.just("word"), position, st.sampled_from(EXTREME_WORDS)))
    else:
        ops.append(st.tuples(st.just("number"), position, st.sampled_from(EXTREME_TEXT)))
    return st.lists(st.one_of(ops), min_size=1, max_size=3)


def mutate(data: bytes, ops: list[tuple]) -> bytes:
    """Apply the operations in turn; positions wrap around the current length."""
    for kind, pos, arg in ops:
        n = max(len(data), 1)
        at = pos % n
        if kind == "flip":
            data = data[:at] + bytes([data[at] ^ arg]) + data[at + 1 :] if data else data
        elif kind == "insert":
            data = data[:at] + arg + data[at:]
        elif kind == "delete":
            data = data[:at] + data[at + arg :]
        elif kind == "repeat":
            data = data[: at + arg] + data[at : at + arg] + data[at + arg :]
        elif kind == "truncate":
            data = data[:at]
        elif kind == "word":
            data = data[:at] + arg + data[at + 4 :]
        elif kind == "number":
            numbers = list(NUMBER.finditer(data))
            if numbers:
                m = numbers[pos % len(numbers)]
                data = data[: m.start()] + arg + data[m.end() :]
    return data


class Hang(Exception):
    pass


@contextlib.contextmanager
def deadline(seconds: float):
    """Fail an in-process example that runs longer than ``seconds`` (SIGALRM, main thread)."""

    def expire(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def peak_mb(who: int = resource.RUSAGE_SELF) -> float:
    return resource.getrusage(who).ru_maxrss / 1024


@pytest.fixture(scope="module")
def memory_bound():
    """The peak memory of this process may grow by at most EXTRA_MB over the whole module."""
    before = peak_mb()
    yield
    assert peak_mb() - before < EXTRA_MB, f"fuzzing raised the peak memory by {peak_mb() - before:.0f} MB"


@pytest.fixture(autouse=True)
def _needs_data():
    if not DATA.is_dir():
        pytest.skip(f"real sample files not found at {DATA}")


#: Examples per in-process test; DEMOKIT_FUZZ_EXAMPLES=1000 for a longer hunt.
EXAMPLES = int(os.environ.get("DEMOKIT_FUZZ_EXAMPLES", "100"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=bool(os.environ.get("CI")),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large],
)


def run_cli(args: list[str], capsys) -> tuple[int, str]:
    """``demokit ARGS`` in-process: its exit code and stderr; any escaping exception fails the test."""
    with deadline(EXAMPLE_SECONDS):
        code = cli.main(args)
    err = capsys.readouterr().err
    assert code in (0, 1), (code, err)
    assert "Traceback" not in err, err
    return code, err


def write_mutant(folder: Path, source: Path, ops: list[tuple]) -> Path:
    path = folder / source.name
    path.write_bytes(mutate(source.read_bytes(), ops))
    return path


def assert_no_output_on_failure(code: int, out: Path) -> None:
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]
    assert not leftovers, leftovers
    assert out.exists() == (code == 0)


@pytest.mark.parametrize("kind", ["asc", "vue", "3d", "bmp"])
def test_loading_a_mutated_file_is_a_value_or_one_positioned_error(kind, memory_bound):
    from demokit.errors import InputError

    @FUZZ
    @given(source=st.sampled_from(SAMPLES[kind]), ops=_ops(binary=kind == "bmp"))
    def check(source, ops):
        with tempfile.TemporaryDirectory() as folder:
            path = write_mutant(Path(folder), source, ops)
            try:
                with deadline(EXAMPLE_SECONDS):
                    load(path)
            except InputError as e:
                assert e.file == path and "\n" not in str(e)

    check()


@pytest.mark.parametrize("kind, output", [("asc", ".vue"), ("3ds", ".vue"), ("3ds", ".asc")])
def test_converting_a_mutated_file_exits_0_or_1_and_leaves_no_partial_output(kind, output, capsys, memory_bound):
    @FUZZ
    @given(source=st.sampled_from(SAMPLES[kind]), ops=_ops(binary=kind == "3ds"))
    def check(source, ops):
        with tempfile.TemporaryDirectory() as folder:
            path = write_mutant(Path(folder), source, ops)
            out = Path(folder) / f"out{output}"
            code, err = run_cli(["convert", str(path), "-o", str(out)], capsys)
            assert code == 0 or err.startswith(str(path)), err
            assert_no_output_on_failure(code, out)

    check()


def test_checking_a_mutated_bundled_script_exits_0_or_1_with_positions(capsys, memory_bound):
    @FUZZ
    @given(source=st.sampled_from(SAMPLES["yaml"]), ops=_ops(binary=False))
    def check(source, ops):
        with tempfile.TemporaryDirectory() as folder:
            path = write_mutant(Path(folder), source, ops)
            code, err = run_cli(["check", str(path), "--assets", str(ASSETS)], capsys)
            lines = err.splitlines()
            assert code == 0 or (lines and all(line.startswith(f"{path}:") for line in lines)), lines

    check()


def test_the_mutation_sources_are_valid_to_begin_with(capsys):
    for kind in ("asc", "vue", "3d", "bmp"):
        for source in SAMPLES[kind]:
            assert load(source) is not None
    for source in SAMPLES["yaml"]:
        assert run_cli(["check", str(source), "--assets", str(ASSETS)], capsys)[0] == 0


def _cli_subprocess(args: list[str], timeout: float) -> subprocess.CompletedProcess:
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    return subprocess.run(
        [sys.executable, "-m", "demokit", *args], capture_output=True, text=True, timeout=timeout, env=env
    )


@settings(max_examples=6, deadline=None, derandomize=bool(os.environ.get("CI")))
@given(
    case=st.sampled_from(["convert-3ds", "check-yaml", "scene-asc", "scene-vue"]),
    ops=_ops(binary=False),
    word=st.sampled_from(EXTREME_WORDS),
    at=st.integers(0, 2**20),
)
def test_the_real_cli_on_mutated_files(case, ops, word, at):
    """A subprocess per example: exit 0 or 1, no traceback, within a time and memory bound."""
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        if case == "convert-3ds":
            path = write_mutant(folder, SAMPLES["3ds"][0], [("word", at, word)] + ops[:1])
            out = folder / "out.vue"
            args = ["convert", str(path), "-o", str(out)]
        elif case == "check-yaml":
            path, out = write_mutant(folder, SAMPLES["yaml"][0], ops), None
            args = ["check", str(path)]
        elif case == "scene-asc":
            path = write_mutant(folder, SAMPLES["asc"][1], ops)
            out = folder / "out.png"
            args = ["scene", str(path), "--size", "80x60", "-o", str(out)]
        else:
            path = write_mutant(folder, SAMPLES["vue"][0], ops)
            out = folder / "out.png"
            scene = DATA / "pcu_199809" / "derived" / "LUDWIG.ASC"
            args = ["scene", str(scene), "--vue", str(path), "--size", "80x60", "-o", str(out)]
        done = _cli_subprocess(args, timeout=180)
        assert done.returncode in (0, 1), done.stderr
        assert "Traceback" not in done.stderr and "Warning" not in done.stderr, done.stderr
        if out is not None:
            assert_no_output_on_failure(done.returncode, out)
    assert peak_mb(resource.RUSAGE_CHILDREN) < CHILD_MB
