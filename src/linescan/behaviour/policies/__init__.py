"""The learned policies the package ships (JSON files, read by :mod:`linescan.behaviour.policy`)."""
