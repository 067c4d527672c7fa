"""linescan.perception."""
