# One Boost.Test executable per stage (template-heavy TUs: keep their number small).
function(sq_add_test name)
  cmake_parse_arguments(T "" "" "LABELS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PRIVATE CGAL::Spectral_quadrangulation Boost::unit_test_framework CGAL::Data)
  add_test(NAME ${name} COMMAND ${name} --log_level=test_suite --report_level=short)
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600
                       ENVIRONMENT "CGAL_DATA_DIR=${CGAL_DATA_DIR}")
endfunction()

sq_add_test(test_discrete_operators LABELS "unit;operators")
sq_add_test(test_eigen_band LABELS "unit;solver")
