"""The software rasterizer: numba kernels drawing triangle batches into a Framebuffer.

One call draws a whole mesh in one of :data:`SHADINGS`; see ``docs/rasterizer.md`` for
the conventions (1/16-pixel grid, top-left rule, 1/z buffer, perspective spans, winding).
"""

from demokit.raster.api import SHADINGS, PhongLight, Projection, draw_mesh, draw_triangles

__all__ = ["SHADINGS", "PhongLight", "Projection", "draw_mesh", "draw_triangles"]
