# The excitation design stage (mrac excite): Fourier trajectories, the criterion, NLopt through
# src/tune/optimizer.cpp.
target_sources(mrac_toolkit PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/fourier_series.cpp
  ${CMAKE_CURRENT_LIST_DIR}/excite_spec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/excitation_problem.cpp
  ${CMAKE_CURRENT_LIST_DIR}/excite.cpp
  ${CMAKE_CURRENT_LIST_DIR}/excite_command.cpp)
