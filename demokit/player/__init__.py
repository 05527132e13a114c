"""The interactive side of demokit: the play loop (:mod:`.loop`) and the scene preview window
(:mod:`.scene_preview`). :class:`Player` and :func:`play` are the entry the commands use."""

from demokit.player.loop import Player, play

__all__ = ["Player", "play"]
