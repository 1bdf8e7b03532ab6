cmake_minimum_required(VERSION 3.22)
project(mrac_toolkit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MRAC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MRAC_BUILD_BENCH "Build the Google Benchmark programs" ON)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Boost 1.74 REQUIRED)           # Boost.Odeint is header-only
find_package(CLI11 REQUIRED)

# The embeddable runtime: the discrete-time MRAC a robot's control loop runs, with the robot
# models it needs (the two-link arm, serial chains); Eigen only (docs/runtime.md).
add_library(mrac_runtime
  src/runtime/runtime.cpp
  src/control/discrete_mrac.cpp
  src/control/discretization.cpp
  src/control/physical_projection.cpp
  src/robot/two_link_planar.cpp
  src/robot/pseudo_inertia.cpp
  src/robot/serial_chain.cpp
  src/robot/chain_description.cpp
  src/robot/chain_model.cpp
  src/common/transfer_function.cpp
  src/common/error.cpp
)
add_library(mrac::runtime ALIAS mrac_runtime)
target_include_directories(mrac_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mrac>)
target_link_libraries(mrac_runtime PUBLIC Eigen3::Eigen)
# Its headers need C++20 (std::numbers, ...): said to every consumer, not left to its default.
target_compile_features(mrac_runtime PUBLIC cxx_std_20)
# Eigen objects cross the library's interface (RuntimeParameters, by value): their layout and
# their heap allocator follow alignments that Eigen derives from the CPU flags. A consumer built
# with -march=native (AVX) freed with its own aligned scheme what the library (SSE2) had taken
# from plain malloc, and crashed. Both are pinned for every consumer: 16-byte alignment at most
# (AVX code then uses unaligned loads), and the system's malloc, 16-byte aligned on 64-bit
# platforms, as the heap. Not under AddressSanitizer, whose malloc promises only 8 bytes (a sanitized
# build is built, and consumed, with one set of flags).
if(CMAKE_SIZEOF_VOID_P EQUAL 8)
  target_compile_definitions(mrac_runtime PUBLIC EIGEN_MAX_ALIGN_BYTES=16)
  if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    target_compile_definitions(mrac_runtime PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
target_compile_options(mrac_runtime PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
set_target_properties(mrac_runtime PROPERTIES EXPORT_NAME runtime)

add_library(mrac_toolkit
  src/config/json_reader.cpp
  src/config/design.cpp
  src/config/chain_section.cpp
  src/io/csv.cpp
  src/io/output_dir.cpp
  src/robot/robot_model_factory.cpp
  src/control/mrac_controller.cpp
  src/control/baseline_controllers.cpp
  src/control/discrete_hajjir_schwartz.cpp
  src/sim/reference_signal.cpp
  src/sim/simulator.cpp
  src/sim/simulation_outputs.cpp
  src/sim/reproduction.cpp
  src/io/plot.cpp
  src/synth/mrac_synthesis.cpp
  src/synth/synthesis_json.cpp
  src/synth/design_synthesis.cpp
  src/inspect/model_command.cpp
  src/export/export_command.cpp
)
add_library(mrac::toolkit ALIAS mrac_toolkit)
# Stages with heavy dependencies add their sources from their own folder, so that only the files
# that use Ceres or NLopt include them.
include(${CMAKE_CURRENT_SOURCE_DIR}/src/identify/sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/src/tune/sources.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/src/robot/sources.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/src/excite/sources.cmake)
target_include_directories(mrac_toolkit PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mrac>)
set_target_properties(mrac_toolkit PROPERTIES EXPORT_NAME toolkit)
target_link_libraries(mrac_toolkit PUBLIC mrac::runtime Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json Boost::headers)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
target_compile_options(mrac_toolkit PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# The runtime's example program: a control loop that links mrac::runtime only.
add_executable(runtime_loop examples/runtime_loop.cpp)
target_link_libraries(runtime_loop PRIVATE mrac::runtime)

add_executable(mrac apps/mrac.cpp)
target_link_libraries(mrac PRIVATE mrac::toolkit CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(mrac PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(mrac PRIVATE MRAC_VERSION="${PROJECT_VERSION}" MRAC_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# cmake --install: both libraries, their headers and a package config, so that another project
# can find_package(mrac) and link mrac::runtime (Eigen only), or, with COMPONENTS toolkit,
# mrac::toolkit (its static library's private dependencies are found again by the config:
# Ceres, NLopt, urdfdom, tinyxml2, nlohmann-json, Boost). Tested by tests/consumer.
include(CMakePackageConfigHelpers)
install(TARGETS mrac_runtime EXPORT mracRuntimeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS mrac_toolkit EXPORT mracToolkitTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Every header but the JSON reader's (it includes nlohmann/json; the installed headers need Eigen only).
file(GLOB_RECURSE MRAC_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src CONFIGURE_DEPENDS src/*.h)
list(REMOVE_ITEM MRAC_HEADERS config/json_reader.h config/chain_section.h)
foreach(h ${MRAC_HEADERS})
  get_filename_component(dir ${h} DIRECTORY)
  install(FILES src/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mrac/${dir})
endforeach()
install(EXPORT mracRuntimeTargets NAMESPACE mrac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrac)
install(EXPORT mracToolkitTargets NAMESPACE mrac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrac)
configure_package_config_file(cmake/mracConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mracConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrac)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mracConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mracConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mracConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrac)

if(MRAC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
option(MRAC_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(MRAC_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
if(MRAC_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
