# A project of someone else's: it finds the installed mrac package and links mrac::runtime only
# (tests/consumer/check.sh builds it against a fresh `cmake --install`).
cmake_minimum_required(VERSION 3.22)
project(mrac_consumer LANGUAGES CXX)
# No CMAKE_CXX_STANDARD: mrac::runtime states the C++20 it needs.
find_package(mrac REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mrac::runtime)
