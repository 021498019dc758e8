# tests for app/io (PCD, LZF)
