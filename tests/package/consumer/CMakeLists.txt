# A project that reuses stereonav's libraries through its installed CMake package, as a user's
# would (tests/package/consumer_test.sh configures it against an install prefix).
cmake_minimum_required(VERSION 3.22)
project(stereonav_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(stereonav 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE stereonav::algo stereonav::io stereonav::hal stereonav::hal_motor stereonav::hal_fake)
