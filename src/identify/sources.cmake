# The identification stage (issue 5): the only files that use Ceres.
find_package(Ceres 2.1 REQUIRED)
target_sources(mrac_toolkit PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/signal.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/identify_spec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/log_data.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/log_checks.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/estimator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/filter_choice.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/identify.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/identify_command.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/physical_fit.cpp
)
target_link_libraries(mrac_toolkit PRIVATE Ceres::ceres)
