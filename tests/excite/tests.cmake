# Excitation design (issue 12): Fourier series, the criterion against identify's own analysis,
# feasibility, reproducibility, the command.
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/excite/fourier_series_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/excite/excite_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/excite/closing_loop_test.cpp
)
