"""linescan.data."""
