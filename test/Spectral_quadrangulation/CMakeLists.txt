# One Boost.Test executable per stage (template-heavy TUs: keep their number small).
# Test cases named */shared_data need ../shared/data: they run as their own ctest entry, and
# only when that folder existed at configure time.
function(sq_add_test name)
  cmake_parse_arguments(T "SHARED_DATA" "" "LABELS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PRIVATE CGAL::Spectral_quadrangulation Boost::unit_test_framework CGAL::Data)
  add_test(NAME ${name} COMMAND ${name} --log_level=test_suite --report_level=short "--run_test=!*/shared_data")
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600
                       ENVIRONMENT "CGAL_DATA_DIR=${CGAL_DATA_DIR}")
  if(SQ_SHARED_DATA_DIR AND T_SHARED_DATA)
    add_test(NAME ${name}_shared_data COMMAND ${name} --log_level=test_suite --report_level=short
             "--run_test=*/shared_data")
    set_tests_properties(${name}_shared_data PROPERTIES LABELS "${T_LABELS};shared_data" TIMEOUT 900
                         ENVIRONMENT "CGAL_DATA_DIR=${CGAL_DATA_DIR};SQ_SHARED_DATA_DIR=${SQ_SHARED_DATA_DIR}")
  endif()
endfunction()

sq_add_test(test_discrete_operators SHARED_DATA LABELS "unit;operators")
sq_add_test(test_eigen_band LABELS "unit;solver")
sq_add_test(test_morse_smale_complex SHARED_DATA LABELS "unit;morse_smale")
sq_add_test(test_quad_mesh_quality LABELS "unit;quality")
sq_add_test(test_controls SHARED_DATA LABELS "unit;controls")
sq_add_test(test_quadrangulation SHARED_DATA LABELS "unit;quadrangulation")

# the same-output test compares Surface_mesh, Polyhedron_3 and, when found, OpenMesh
if(TARGET OpenMesh::OpenMesh)
  target_link_libraries(test_quadrangulation PRIVATE OpenMesh::OpenMesh)
  target_compile_definitions(test_quadrangulation PRIVATE SQ_TEST_HAVE_OPENMESH)
endif()
