"""Sync with the GNU Rocket editor: its wire protocol, its files, and live keys.

- :mod:`.protocol`: the TCP messages, decoded from a byte stream that arrives in pieces;
- :mod:`.client`: a non-blocking connection that reconnects by itself;
- :mod:`.files`: the editor's ``.rocket`` XML and the player's binary ``.track`` files;
- :mod:`.params`: Rocket tracks (rows) as demokit parameters, and their names;
- :mod:`.sources`: ``.rocket`` track sources in a script (``sync:`` and per parameter);
- :mod:`.session`: the player's side of a live session (called once per frame).
"""
