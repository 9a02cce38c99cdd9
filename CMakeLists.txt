cmake_minimum_required(VERSION 3.16...3.25)
project(Spectral_quadrangulation VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 rather than CMake's -O3: the same speed here, and template-heavy TUs compile faster.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# include(CTest) must precede find_package(CGAL): CGAL declares BUILD_TESTING OFF otherwise.
include(CTest)

# CGAL's data set (meshes/) comes in libcgal-demo's data.tar.gz; unpack it into the build tree
# and point CGAL_DATA_DIR at it before find_package(CGAL), so CGAL::data_file_path() finds it.
set(CGAL_DATA_DIR "${CMAKE_BINARY_DIR}/data" CACHE PATH "Folder holding CGAL's meshes/")
find_file(SQ_CGAL_DATA_ARCHIVE data.tar.gz PATHS /usr/share/doc/libcgal-dev NO_DEFAULT_PATH)
if(SQ_CGAL_DATA_ARCHIVE AND NOT EXISTS "${CGAL_DATA_DIR}/meshes/elephant.off")
  file(ARCHIVE_EXTRACT INPUT ${SQ_CGAL_DATA_ARCHIVE} DESTINATION ${CMAKE_BINARY_DIR}
       PATTERNS "data/meshes/*")
endif()
if(NOT EXISTS "${CGAL_DATA_DIR}/meshes/elephant.off")
  message(WARNING "CGAL's data set not found (install libcgal-demo or set CGAL_DATA_DIR); "
                  "tests on CGAL meshes are skipped.")
endif()

find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(CGAL_Eigen3_support)
find_package(Spectra 1.0 REQUIRED CONFIG)
find_package(SQ_SuiteSparse)
find_package(TBB QUIET)
include(CGAL_TBB_support)
find_package(OpenMesh CONFIG QUIET)
if(TARGET OpenMeshCore AND NOT TARGET OpenMesh::OpenMesh)
  add_library(OpenMesh::OpenMesh INTERFACE IMPORTED)
  set_target_properties(OpenMesh::OpenMesh PROPERTIES INTERFACE_LINK_LIBRARIES OpenMeshCore
    INTERFACE_COMPILE_DEFINITIONS "CGAL_USE_OPENMESH;_USE_MATH_DEFINES;NOMINMAX")
endif()
find_package(Boost 1.74 COMPONENTS unit_test_framework)

# The header-only package target.
add_library(Spectral_quadrangulation INTERFACE)
add_library(CGAL::Spectral_quadrangulation ALIAS Spectral_quadrangulation)
target_include_directories(Spectral_quadrangulation INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(Spectral_quadrangulation INTERFACE cxx_std_17)
target_link_libraries(Spectral_quadrangulation INTERFACE CGAL::CGAL CGAL::Eigen3_support Spectra::Spectra)
if(TARGET SQ::CHOLMOD)
  target_link_libraries(Spectral_quadrangulation INTERFACE SQ::CHOLMOD)
  target_compile_definitions(Spectral_quadrangulation INTERFACE CGAL_SQ_USE_CHOLMOD)
endif()
if(TARGET SQ::UMFPACK)
  target_link_libraries(Spectral_quadrangulation INTERFACE SQ::UMFPACK)
  target_compile_definitions(Spectral_quadrangulation INTERFACE CGAL_SQ_USE_UMFPACK)
endif()
if(TARGET CGAL::TBB_support)
  target_link_libraries(Spectral_quadrangulation INTERFACE CGAL::TBB_support)
endif()

message(STATUS "Spectral_quadrangulation: CHOLMOD=${SQ_SuiteSparse_FOUND} TBB=${TBB_FOUND} "
               "OpenMesh=${OpenMesh_FOUND} Boost.Test=${Boost_UNIT_TEST_FRAMEWORK_FOUND}")

# Meshes of ../shared/data (models like the paper's) when that folder is beside the checkout.
get_filename_component(SQ_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
if(NOT EXISTS "${SQ_SHARED_DATA_DIR}/README.md")
  set(SQ_SHARED_DATA_DIR "")
endif()

# One CI configuration builds the tests under AddressSanitizer and UndefinedBehaviorSanitizer.
option(SQ_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(SQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_subdirectory(examples/Spectral_quadrangulation)
if(BUILD_TESTING AND TARGET Boost::unit_test_framework)
  add_subdirectory(test/Spectral_quadrangulation)
endif()
# the manual: doxygen must build it without a warning, with every figure it names
find_program(SQ_DOXYGEN doxygen)
if(BUILD_TESTING AND SQ_DOXYGEN)
  add_test(NAME doc_doxygen COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/doc/Spectral_quadrangulation/check_doxygen.sh
                                    ${CMAKE_CURRENT_BINARY_DIR}/doc)
  set_tests_properties(doc_doxygen PROPERTIES LABELS "doc")
endif()
option(SQ_BUILD_BENCHMARKS "Build the benchmark/ programs" ON)
if(SQ_BUILD_BENCHMARKS)
  add_subdirectory(benchmark/Spectral_quadrangulation)
endif()

# Install: headers, the INTERFACE target and a CMake package config.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY include/CGAL DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS Spectral_quadrangulation EXPORT Spectral_quadrangulationTargets)
install(EXPORT Spectral_quadrangulationTargets NAMESPACE CGAL::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Spectral_quadrangulation)
configure_package_config_file(cmake/Spectral_quadrangulationConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/Spectral_quadrangulationConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Spectral_quadrangulation)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/Spectral_quadrangulationConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/Spectral_quadrangulationConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/Spectral_quadrangulationConfigVersion.cmake
              cmake/FindSQ_SuiteSparse.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Spectral_quadrangulation)
