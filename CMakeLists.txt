cmake_minimum_required(VERSION 3.25)
project(ovmcert VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(OVM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OVM_BUILD_BENCH "Build the Google Benchmark programs" ON)

# IEEE semantics are part of the soundness argument: directed rounding must not be
# optimised away, and no contraction into FMA may change a rounded result.
set(OVM_IEEE_FLAGS -frounding-math -ffp-contract=off -fno-fast-math)
set(OVM_WARNINGS -Wall -Wextra -Wpedantic)

find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MPFR REQUIRED IMPORTED_TARGET mpfr)
find_package(Threads REQUIRED)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

string(TOUPPER "${CMAKE_BUILD_TYPE}" OVM_BT)
string(JOIN " " OVM_FLAGS_STR ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${OVM_BT}} ${OVM_IEEE_FLAGS})
set(OVM_BUILD_INFO ${CMAKE_BINARY_DIR}/generated/ovm/build_info.hpp)
add_custom_target(ovm_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${OVM_BUILD_INFO}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_CXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID}
          -DCMAKE_CXX_COMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION}
          "-DOVM_FLAGS_STR=${OVM_FLAGS_STR}" -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${OVM_BUILD_INFO}
  COMMENT "Recording the git commit of this build")

# The paper's blueprint (blueprint/labels.json) is embedded, so an installed binary needs no
# source tree; editing the file re-runs this step.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/blueprint/labels.json)
file(READ ${CMAKE_SOURCE_DIR}/blueprint/labels.json OVM_BLUEPRINT_JSON)
configure_file(cmake/blueprint_labels.hpp.in ${CMAKE_BINARY_DIR}/generated/ovm/blueprint_labels.hpp @ONLY)

# The library in layers, one folder each: the arithmetic (intervals, rounding, jets, vector
# lanes), the model, the provers, the simulation and the certificates, with the command-line
# frame in io/ (src/mpi is linked into certify-atlas only).
set(OVM_LAYERS arithmetic model provers simulation certificates io)
list(TRANSFORM OVM_LAYERS PREPEND ${CMAKE_SOURCE_DIR}/src/ OUTPUT_VARIABLE OVM_LAYER_DIRS)
list(TRANSFORM OVM_LAYER_DIRS APPEND /*.cpp OUTPUT_VARIABLE OVM_SOURCE_GLOBS)
file(GLOB OVM_SOURCES CONFIGURE_DEPENDS ${OVM_SOURCE_GLOBS})
add_library(ovm STATIC ${OVM_SOURCES})
add_dependencies(ovm ovm_build_info)
target_include_directories(ovm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ovm PUBLIC cxx_std_20)
target_compile_options(ovm PUBLIC ${OVM_IEEE_FLAGS} PRIVATE ${OVM_WARNINGS})
# The path kernel and its normals (Philox, the ziggurat) also run on AVX2 and AVX-512 vectors, in
# functions compiled for those into which every template on the vectors is inlined (gnu::flatten;
# simd_dispatch.hpp), so no such vector crosses a call compiled without AVX: GCC's ABI notes on
# those templates before inlining do not apply.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/simulation/sde.cpp
  ${CMAKE_SOURCE_DIR}/src/simulation/normals.cpp ${CMAKE_SOURCE_DIR}/src/simulation/rng.cpp
  ${CMAKE_SOURCE_DIR}/src/arithmetic/simd_dispatch.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
target_link_libraries(ovm PUBLIC Boost::boost Eigen3::Eigen nlohmann_json::nlohmann_json
  CLI11::CLI11 PkgConfig::MPFR Threads::Threads)

# One certification executable per proofs/*.cpp (certify-constants, ..., the driver).
file(GLOB OVM_PROOFS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/proofs/*.cpp)
foreach(src ${OVM_PROOFS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${OVM_WARNINGS})
  target_link_libraries(${name} PRIVATE ovm)
  list(APPEND OVM_PROOF_TARGETS ${name})
endforeach()

# MPI is optional: certify-atlas --mpi shares its pieces over ranks where MPI is found, and
# check-stochastic --mpi its paths.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(certify-atlas PRIVATE ${CMAKE_SOURCE_DIR}/src/mpi/atlas_mpi.cpp)
  target_sources(check-stochastic PRIVATE ${CMAKE_SOURCE_DIR}/src/mpi/stochastic_mpi.cpp)
  foreach(t certify-atlas check-stochastic)
    target_sources(${t} PRIVATE ${CMAKE_SOURCE_DIR}/src/mpi/mpi.cpp)  # ovm/io/mpi.hpp
    target_link_libraries(${t} PRIVATE MPI::MPI_CXX)
    target_compile_definitions(${t} PRIVATE OVM_HAVE_MPI)
  endforeach()
else()
  message(STATUS "MPI not found: certify-atlas and check-stochastic are built without --mpi")
endif()

# cmake --install: the library, its headers, the executables, a CMake package
# (find_package(ovmcert) gives ovmcert::ovm with the include paths and the soundness flags)
# and a pkg-config file.
install(TARGETS ovm EXPORT ovmcertTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ${OVM_PROOF_TARGETS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/ovm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${OVM_BUILD_INFO} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ovm)
set(OVM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ovmcert)
install(EXPORT ovmcertTargets NAMESPACE ovmcert:: DESTINATION ${OVM_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/ovmcertConfig.cmake.in
  ${CMAKE_BINARY_DIR}/ovmcertConfig.cmake INSTALL_DESTINATION ${OVM_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ovmcertConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ovmcertConfig.cmake ${CMAKE_BINARY_DIR}/ovmcertConfigVersion.cmake
  DESTINATION ${OVM_CMAKE_DIR})
string(JOIN " " OVM_PC_CFLAGS ${OVM_IEEE_FLAGS})
# Relocatable: the prefix is found from the .pc file's own folder.
file(RELATIVE_PATH OVM_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${CMAKE_SOURCE_DIR}/cmake/ovmcert.pc.in ${CMAKE_BINARY_DIR}/ovmcert.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/ovmcert.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(OVM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OVM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
