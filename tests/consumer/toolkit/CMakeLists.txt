# A project of someone else's that links the whole toolkit: find_package(mrac COMPONENTS toolkit)
# (tests/consumer/check.sh builds it against a fresh `cmake --install`).
cmake_minimum_required(VERSION 3.22)
project(mrac_toolkit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(mrac REQUIRED COMPONENTS toolkit)
add_executable(toolkit_consumer main.cpp)
target_link_libraries(toolkit_consumer PRIVATE mrac::toolkit)
