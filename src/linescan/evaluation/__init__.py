"""linescan.evaluation."""
