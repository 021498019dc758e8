# tests for board/sim
