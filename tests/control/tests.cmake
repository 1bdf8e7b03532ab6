# The controllers' building blocks (src/control): the physically consistent projection of a
# chain's estimate (issue 13).
target_sources(mrac_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/control/physical_projection_test.cpp)
