"""The text effect with a font file: FreeType anti-aliasing on a palette ramp, kerning,
UTF-8 umlauts, BDF bitmap fonts, and clear errors. Fonts come from Debian's
fonts-dejavu-core (installed by .ci/run); the project ships none."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from demokit_effects import _common, _truetype
from demokit_effects.text import Text

from demokit.errors import InputError
from demokit.framebuffer import Framebuffer

DEJAVU = Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
RANGE = (32, 63)


@pytest.fixture
def dejavu() -> Path:
    if not DEJAVU.is_file():
        pytest.skip(f"{DEJAVU} not found: apt-get install fonts-dejavu-core")
    return DEJAVU


def draw(params, size=(320, 80)):
    return _common.draw_once(Text, params, size=size, palette_range=RANGE)[1]


def test_anti_aliasing_lands_on_the_ramp_from_paper_to_ink(dejavu):
    fb = draw({"text": "Demo", "font": str(dejavu), "size": 20, "levels": 8, "ink": "#ff8000", "shadow": False})
    used = set(np.unique(fb.pixels).tolist()) - {0}
    assert used <= set(range(32, 40)), "only the 8 ramp entries are drawn"
    assert len(used) >= 6, "edges use the in-between levels"
    ramp = fb.palette[32:40].astype(int)
    assert ramp[-1].tolist() == [255, 128, 0]
    assert np.all(np.diff(ramp[:, 0]) > 0), "the ramp brightens from paper (black) to ink"


def test_shadow_takes_the_entry_after_the_ramp(dejavu):
    fb = draw({"text": "Demo", "font": str(dejavu), "size": 20, "levels": 4, "shadow_ink": "#0000ff"})
    assert 36 in np.unique(fb.pixels) and fb.palette[36].tolist() == [0, 0, 255]


def test_umlauts_and_sharp_s_are_drawn(dejavu):
    font = _truetype.open_font(str(dejavu))
    (u, uml), _ = _truetype.line_levels(font, ["u", "ü"], 40.0, 8)
    first_row = [int(np.nonzero(m.any(axis=1))[0][0]) for m in (u, uml)]
    assert first_row[1] < first_row[0] - 3, "the dots sit above the x-height, on the same baseline"
    assert u.shape[0] == uml.shape[0]
    (s,), _ = _truetype.line_levels(font, ["ß"], 40.0, 8)
    assert s.sum() > 0


def test_kerning_pulls_pairs_together(dejavu):
    font = _truetype.open_font(str(dejavu))
    pair = _truetype.text_width(font, "AV", 40.0)
    apart = _truetype.text_width(font, "A", 40.0) + _truetype.text_width(font, "V", 40.0)
    assert pair < apart


def test_text_is_sized_in_320_wide_units(dejavu):
    small = draw({"text": "Ab", "font": str(dejavu), "size": 16, "shadow": False}, size=(320, 60))
    large = draw({"text": "Ab", "font": str(dejavu), "size": 16, "shadow": False}, size=(640, 120))
    ratio = (large.pixels != 0).sum() / (small.pixels != 0).sum()
    assert 3.3 < ratio < 4.7, "twice the width: four times the ink"


BDF = """STARTFONT 2.1
FONT -demokit-test-medium-r-normal--8-80-75-75-c-80-iso10646-1
SIZE 8 75 75
FONTBOUNDINGBOX 8 8 0 0
STARTPROPERTIES 2
FONT_ASCENT 8
FONT_DESCENT 0
ENDPROPERTIES
CHARS 1
STARTCHAR A
ENCODING 65
SWIDTH 1000 0
DWIDTH 8 0
BBX 8 8 0 0
BITMAP
18
24
42
42
7E
42
42
00
ENDCHAR
ENDFONT
"""


def test_bdf_bitmap_font_draws_its_strike_scaled(tmp_path):
    path = tmp_path / "a.bdf"
    path.write_text(BDF)
    fb = draw({"text": "A", "font": str(path), "size": 16, "shadow": False, "levels": 2}, size=(320, 60))
    ink = fb.pixels != 0
    assert ink.sum() > 0
    rows = np.nonzero(ink.any(axis=1))[0]
    assert rows.max() - rows.min() + 1 == 14, "7 inked rows of the 8-pixel strike, doubled"


def test_a_file_that_is_not_a_font_is_one_clear_error(tmp_path):
    bad = tmp_path / "bad.ttf"
    bad.write_text("not a font")
    with pytest.raises(InputError, match="bad.ttf.*cannot read font"):
        draw({"text": "x", "font": str(bad)})


def test_the_readme_font_example_renders_its_line(dejavu, tmp_path):
    import re

    from demokit.runner import Runner
    from demokit.script import load_demo

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    (block,) = [b for b in re.findall(r"```yaml\n(.*?)```", readme, re.S) if "font:" in b]
    font = re.search(r"font: (\S+)", block).group(1)
    if not Path(font).is_file():
        pytest.skip(f"{font} not found: apt-get install fonts-dejavu-core")
    script = tmp_path / "greeting.yaml"
    script.write_text(block, encoding="utf-8")
    demo = load_demo(script)
    fb = Framebuffer(demo.width, demo.height)
    Runner(demo).render(1.0, fb)
    inked = np.nonzero((fb.pixels >= 1) & (fb.pixels <= 8))
    assert len(np.unique(fb.pixels[inked])) == 8, "all eight ramp levels appear"
    assert inked[1].min() > 0 and inked[1].max() < demo.width - 1, "the line fits the screen"
