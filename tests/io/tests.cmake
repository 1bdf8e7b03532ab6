# Plots: PlotSpec's gnuplot scripts, and what simulate and tune draw (issue 13); the CSV reader.
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/io/plot_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/csv_test.cpp
)
