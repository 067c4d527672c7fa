"""The robots the control loop drives: the simulated one (:mod:`~linescan.platform.simulated`),
the real Khepera over its serial line (:mod:`~linescan.platform.khepera`), the virtual Khepera
that answers its protocol from the simulator, and Webots.

They implement the contract in :mod:`linescan.representations.robot`; nothing is imported here,
so that a controller of the real robot does not load pymunk and the simulator.
"""
