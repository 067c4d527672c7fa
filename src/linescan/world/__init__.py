"""linescan.world."""
