# tests for hal/
