# The tuner: NLopt's C++ API (Debian: libnlopt-cxx-dev), used only by src/tune/optimizer.cpp.
find_path(MRAC_NLOPT_CXX_DIR NLoptConfig.cmake
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx /usr/lib/cmake/nlopt_cxx NO_DEFAULT_PATH)
find_package(NLopt 2.7 REQUIRED CONFIG HINTS ${MRAC_NLOPT_CXX_DIR})
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "NLopt's C++ library (NLopt::nlopt_cxx) not found: install libnlopt-cxx-dev")
endif()
target_sources(mrac_toolkit PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tune/tune_spec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tune/tune_problem.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tune/optimizer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/tune/tune_command.cpp)
target_link_libraries(mrac_toolkit PRIVATE NLopt::nlopt_cxx)
find_package(Threads REQUIRED)
target_link_libraries(mrac_toolkit PUBLIC Threads::Threads)
