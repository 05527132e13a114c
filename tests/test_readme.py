"""The README's examples work as written."""

import re
from pathlib import Path

import numpy as np
from sound import write_tone

from demokit.effect import Context, Frame
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import load_demo

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def block(language: str) -> str:
    return re.search(rf"```{language}\n(.*?)```", README, re.S).group(1)


def test_the_two_setup_commands_open_the_readme():
    first = block("sh").splitlines()
    assert first[0].startswith("pip install . && demokit play")
    assert first[1].startswith("pip install -e '.[test]' && python -m pytest -q")


def test_ci_runs_the_readme_test_command():
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    assert "pip install -e '.[test]' && python -m pytest -q" in ci


def test_the_script_example_loads_and_renders(tmp_path):
    script = tmp_path / "sunrise.yaml"
    script.write_text(block("yaml"))
    write_tone(tmp_path / "sunrise.ogg")
    demo = load_demo(script)
    assert [c.effect for c in demo.clips] == ["plasma", "text"]
    fb = Framebuffer(demo.width, demo.height)
    Runner(demo).render(demo.tempo.seconds(12), fb)
    assert len(np.unique(fb.pixels)) > 10


def test_the_effect_example_draws_bands():
    namespace: dict = {}
    exec(block("python"), namespace)
    effect = namespace["Stripes"]()
    effect.setup(Context(64, 40, (16, 23)))
    fb = Framebuffer(64, 40)
    effect.draw(Frame(fb, t=0.0, beat=0.5, params={"bands": 4}, palette_range=(16, 23)))
    assert fb.pixels.min() >= 16 and fb.pixels.max() <= 23
    assert (fb.pixels == fb.pixels[:, :1]).all()
    assert len(np.unique(fb.pixels)) == 5  # four bands, shifted half a band by the beat
