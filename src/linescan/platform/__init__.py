"""The robots the control loop drives: the simulated one (:mod:`~linescan.platform.simulated`),
the Khepera over its serial line and the virtual Khepera that answers its protocol from the
simulator (the package :mod:`~linescan.platform.khepera`), and Webots
(:mod:`~linescan.platform.webots`).

They implement the contract in :mod:`linescan.representations.robot`; nothing is imported here,
so that a controller of the real robot does not load pymunk and the simulator.
"""
