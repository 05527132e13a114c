"""docs/effects.md stays true: every parameter documented, the example effect works."""

import re
from pathlib import Path

import demokit_effects
import numpy as np
from demokit_effects import _common

DOC = (Path(__file__).resolve().parents[1] / "docs" / "effects.md").read_text(encoding="utf-8")


def built_ins():
    found = []
    demokit_effects.register_effects(found.append)
    return found


def test_every_effect_and_parameter_is_documented():
    for cls in built_ins():
        if cls.name in ("plasma", "solid"):  # documented with the script format
            continue
        table = DOC.split(f"Parameters of `{cls.name}`:")[1].split("\n\n")[1]
        for name in cls.params:
            assert f"| `{name}` |" in table, f"{cls.name}.{name} missing from docs/effects.md"


def test_the_example_effect_runs_and_keeps_to_its_range():
    code = re.search(r"```python\n(.*?)```", DOC, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, "docs/effects.md", "exec"), namespace)
    stripes = namespace["Stripes"]
    _, fb = _common.draw_once(stripes, size=(64, 8), palette_range=(10, 13))
    assert set(np.unique(fb.pixels)) == {10, 11, 12, 13}
    assert fb.pixels[0, 0] != fb.pixels[0, 8]
