"""The loops that play in the simulator, each through the one control loop.

:mod:`~linescan.play.match` plays the match conditions in batches of episodes,
:mod:`~linescan.play.search` the lost-ball search trials, :mod:`~linescan.play.episodes`
generates the ``episodes`` sequences (a robot's frames while it plays),
:mod:`~linescan.play.tournament` plays controllers against each other (named in
:mod:`~linescan.play.controllers`), and :mod:`~linescan.play.virtual_match` puts a simulated
match behind a virtual Khepera (what ``linescan serve-serial`` runs). They may read the
simulator's truth (:mod:`~linescan.play.truth`); the controllers they run never do.
"""
