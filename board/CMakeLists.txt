# board/: one folder per board (data + composition root). sim/ also holds the synthetic-world
# generators used by the demo, the tests and the benchmarks.
add_subdirectory(sim)
