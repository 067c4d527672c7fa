"""Model files the package ships (JSON, loaded without running code)."""
