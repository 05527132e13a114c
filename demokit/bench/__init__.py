"""``demokit bench``: the rasterizer's fixed scenes (raster), the other parts of a frame
(parts, suites) and the comparison with Mesa llvmpipe (llvmpipe)."""
