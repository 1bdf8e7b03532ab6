add_executable(mrac_bench paper_mrac_bench.cpp tune_bench.cpp excite_bench.cpp runtime_bench.cpp libm_bench.cpp)
target_link_libraries(mrac_bench PRIVATE mrac::toolkit benchmark::benchmark_main)
target_compile_definitions(mrac_bench PRIVATE MRAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# glibc's vector math library (libc6-dev on x86-64), only for libm_bench.cpp's comparison.
find_library(MRAC_LIBMVEC_LIBRARY mvec)
if(MRAC_LIBMVEC_LIBRARY AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_link_libraries(mrac_bench PRIVATE ${MRAC_LIBMVEC_LIBRARY})
  target_compile_definitions(mrac_bench PRIVATE MRAC_BENCH_LIBMVEC)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/identify_bench.cpp)
  target_sources(mrac_bench PRIVATE identify_bench.cpp)
endif()
# Serial-chain dynamics next to Orocos KDL (kdl_parser's CMake config needs ROS ament, hence
# find_library).
find_package(orocos_kdl REQUIRED)
find_library(MRAC_KDL_PARSER_LIBRARY kdl_parser REQUIRED)
target_sources(mrac_bench PRIVATE chain_bench.cpp chain_sim_bench.cpp)
target_include_directories(mrac_bench PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mrac_bench PRIVATE ${orocos_kdl_LIBRARIES} ${MRAC_KDL_PARSER_LIBRARY})
