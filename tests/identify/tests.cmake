# The identification tests (issues 5, 7 and 13). Suites are named Identify* (run with
# --gtest_filter='Identif*').
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/synthetic_log.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/identify_signal_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/identify_input_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/identify_synthetic_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/identify_command_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/real_arm_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/log_checks_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/identify_filter_test.cpp
)
