"""Draw a render's frames in worker processes: a local Dask cluster, or one at a scheduler address.

A frame is a pure function of its time, so frame ranges (chunks) are drawn anywhere and
come back in frame order; the writer sees exactly the frames a serial render draws.
Workers need nothing but demokit: the script, its assets and plugin files travel to them
as one archive (:mod:`demokit.farm.ship`). A worker that dies has its chunks redrawn by
another (Dask reschedules them); closing the frame stream cancels what is in flight.
"""

from demokit.farm.frames import farmed_frames

__all__ = ["farmed_frames"]
