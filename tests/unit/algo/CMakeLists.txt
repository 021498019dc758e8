# tests for algo/
