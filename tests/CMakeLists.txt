find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mrac_tests
  test_util.cpp
  common/all_finite_test.cpp
  common/anchored_sincos_test.cpp
  config/design_test.cpp
  robot/two_link_planar_test.cpp
  synth/mrac_synthesis_test.cpp
  apps/cli_test.cpp
  apps/pipeline_test.cpp
)
include(${CMAKE_CURRENT_SOURCE_DIR}/identify/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/sim/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/control/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/reliability/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/tune/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/robot/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/excite/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/io/tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/docs/tests.cmake OPTIONAL)
target_link_libraries(mrac_tests PRIVATE mrac::toolkit GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(mrac_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(mrac_tests PRIVATE -Wall -Wextra)
target_compile_definitions(mrac_tests PRIVATE
  MRAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRAC_BINARY="$<TARGET_FILE:mrac>"
  MRAC_RUNTIME_LOOP="$<TARGET_FILE:runtime_loop>")
add_dependencies(mrac_tests mrac runtime_loop)
gtest_discover_tests(mrac_tests DISCOVERY_TIMEOUT 60)
# The installed package: cmake --install into a scratch prefix, a consumer project built against
# it with find_package(mrac), linking mrac::runtime only, and one linking mrac::toolkit (issue 11).
add_test(NAME InstalledPackage.ConsumersFindAndLinkTheRuntimeAndTheToolkit
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.sh ${CMAKE_BINARY_DIR} $<TARGET_FILE:mrac>
                 "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}")
# (The consumer is compiled as this build is: a sanitized build's library needs the sanitizer flags.)
