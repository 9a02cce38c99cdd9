# Examples: each runs without arguments (CGAL's data set through CGAL::data_file_path).
if(NOT TARGET CGAL::Spectral_quadrangulation)
  cmake_minimum_required(VERSION 3.16...3.25)
  project(Spectral_quadrangulation_examples LANGUAGES CXX)
  find_package(Spectral_quadrangulation REQUIRED)
endif()

add_executable(mesh_spectrum mesh_spectrum.cpp)
target_link_libraries(mesh_spectrum PRIVATE CGAL::Spectral_quadrangulation CGAL::Data)

add_executable(quadrangulate quadrangulate.cpp)
target_link_libraries(quadrangulate PRIVATE CGAL::Spectral_quadrangulation CGAL::Data)
# one idea each, each runnable without arguments and run by CTest
set(SQ_EXAMPLES surface_mesh_quadrangulation polyhedron_quadrangulation direction_field_quadrangulation
                sizing_field_quadrangulation feature_edges_quadrangulation node_constraints_quadrangulation
                quality_report custom_solver_traits)
foreach(example ${SQ_EXAMPLES})
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE CGAL::Spectral_quadrangulation CGAL::Data)
endforeach()
if(TARGET OpenMesh::OpenMesh)
  add_executable(openmesh_quadrangulation openmesh_quadrangulation.cpp)
  target_link_libraries(openmesh_quadrangulation PRIVATE CGAL::Spectral_quadrangulation CGAL::Data OpenMesh::OpenMesh)
endif()

if(BUILD_TESTING)
  foreach(example ${SQ_EXAMPLES} openmesh_quadrangulation)
    if(TARGET ${example})
      add_test(NAME example_${example} COMMAND ${example} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(example_${example} PROPERTIES LABELS "unit;example")
    endif()
  endforeach()
  # the README's first command: the default run on CGAL's elephant must succeed (exit status 0)
  add_test(NAME example_quadrangulate COMMAND quadrangulate WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example_quadrangulate PROPERTIES LABELS "unit")
  # every option does what it says (files made by the script, knot1 from CGAL's data set)
  set(SQ_TOOL_TEST ${CMAKE_CURRENT_SOURCE_DIR}/../../test/Spectral_quadrangulation/scripts/test_quadrangulate_tool.sh)
  if(EXISTS ${SQ_TOOL_TEST} AND CGAL_DATA_DIR)
    add_test(NAME quadrangulate_options
             COMMAND sh ${SQ_TOOL_TEST} $<TARGET_FILE:quadrangulate> ${CGAL_DATA_DIR}/meshes/knot1.off
                     ${CMAKE_CURRENT_BINARY_DIR}/quadrangulate_options)
    set_tests_properties(quadrangulate_options PROPERTIES LABELS "unit;tool" TIMEOUT 600)
    # the default run on every mesh of the benchmark set here, its report checked against the file
    set(SQ_BENCHMARK_SET_ARGS $<TARGET_FILE:quadrangulate> ${CGAL_DATA_DIR}/meshes)
    if(SQ_SHARED_DATA_DIR)   # ../shared/data (top-level CMakeLists.txt)
      list(APPEND SQ_BENCHMARK_SET_ARGS ${SQ_SHARED_DATA_DIR})
    endif()
    add_test(NAME quadrangulate_benchmark_set
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../test/Spectral_quadrangulation/scripts/test_benchmark_set.sh
                     ${SQ_BENCHMARK_SET_ARGS} ${CMAKE_CURRENT_BINARY_DIR}/benchmark_set)
    set_tests_properties(quadrangulate_benchmark_set PROPERTIES LABELS "tool;shared_data" TIMEOUT 2400)
    # every mesh of CGAL's data/meshes: quads or a refusal by name, never a failure or a crash
    add_test(NAME quadrangulate_cgal_data_sweep
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../test/Spectral_quadrangulation/scripts/test_cgal_data_sweep.sh
                     $<TARGET_FILE:quadrangulate> ${CGAL_DATA_DIR}/meshes ${CMAKE_CURRENT_BINARY_DIR}/cgal_data_sweep)
    set_tests_properties(quadrangulate_cgal_data_sweep PROPERTIES LABELS "tool" TIMEOUT 1800)
  endif()
endif()
