# Oracle tests of the closed-loop simulator, the controllers and the projection (issue 3).
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/allocation_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/adaptation_law_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/baseline_investigation_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/projection_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/reference_signal_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/controllers_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/simulator_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/trajectory_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/feasibility_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/guardrails_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/discrete_controller_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/computation_delay_test.cpp
)
# The embeddable runtime and mrac export (issue 11).
target_sources(mrac_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime/runtime_test.cpp)
