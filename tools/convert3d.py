#!/usr/bin/env python3
"""Standalone converter: the same code as ``demokit convert``, without the demokit CLI.

python tools/convert3d.py PCMAG.3DS -o pcmag.vue
"""

import sys

from demokit.cli import main

if __name__ == "__main__":
    sys.exit(main(["convert", *sys.argv[1:]]))
