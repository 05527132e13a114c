"""Ship a demo: collect its files, write them with a manifest into one archive, open one safely.

``collect`` finds what a script uses exactly as play and render do (it records every asset
lookup while loading the script and setting up its effects); ``write_archive`` and
``archive_bytes`` write that collection as a zip; ``open_archive`` checks an archive (names,
links, sizes, hashes) and unpacks it into a private temporary folder, returning the script
to load. ``demokit pack`` and the SCRIPT argument of play, render and check are built on these.
"""

from demokit.pack.archive import MANIFEST, archive_bytes, write_archive
from demokit.pack.collect import Collection, collect
from demokit.pack.unpack import Limits, open_archive

__all__ = ["MANIFEST", "Collection", "Limits", "archive_bytes", "collect", "open_archive", "write_archive"]
