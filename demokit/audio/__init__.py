"""Music as a source of tracks: the music file is analysed once (bands, loudness, onsets,
tempo), cached by content hash, and scripts drive parameters, flashes and markers from it.

Everything is computed from the file with fixed-size float64 FFT frames, so ``play``,
``render`` and every process see the same numbers. See ``docs/script-format.md``.
"""
