# Reliability under bad input and faults (issue 6): the bad-input corpus (tests/data/bad),
# atomic outputs, divergence, determinism, long and large runs, the tutorial.
# Suites are named Reliability*; the long/large runs are ReliabilityLong* (docs/reliability.md).
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/reliability_util.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/bad_input_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/atomic_output_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/divergence_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/determinism_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/long_run_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reliability/tutorial_test.cpp
)
