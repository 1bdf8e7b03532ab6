# A project of someone else's: it finds the installed mrac package and links mrac::runtime only
# (tests/consumer/check.sh builds it against a fresh `cmake --install`).
cmake_minimum_required(VERSION 3.22)
project(mrac_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(mrac REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mrac::runtime)
