# Serial chains: dynamics, base parameters and the loaders of robot descriptions.
# (serial_chain, chain_description and chain_model are the runtime's: CMakeLists.txt.)
foreach(f base_parameters.cpp dh_table.cpp urdf_loader.cpp inertia_check.cpp)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${f})
    target_sources(mrac_toolkit PRIVATE ${CMAKE_CURRENT_LIST_DIR}/${f})
  endif()
endforeach()
# urdfdom is used by urdf_loader.cpp only; tinyxml2 (Debian libtinyxml2-dev) checks the XML first,
# because urdfdom's parser reports no line numbers.
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
target_link_libraries(mrac_toolkit PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2)
