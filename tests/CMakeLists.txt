find_package(GTest REQUIRED)
include(GoogleTest)

add_library(ovm_test_support STATIC support/main.cpp support/mpfr_ref.cpp)
target_include_directories(ovm_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_options(ovm_test_support PRIVATE ${OVM_WARNINGS})
target_link_libraries(ovm_test_support PUBLIC ovm GTest::gtest)

# tests/unit/*.cpp: fast unit tests (label "unit"); tests/slow/*.cpp: label "slow".
foreach(kind unit slow)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*.cpp)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${OVM_WARNINGS})
    target_link_libraries(${name} PRIVATE ovm_test_support)
    target_compile_definitions(${name} PRIVATE
      OVM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" OVM_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(${name} PROPERTIES LABELS ${kind} DISCOVERY_TIMEOUT 60)
  endforeach()
endforeach()

if(MPIEXEC_EXECUTABLE AND MPI_CXX_FOUND)
  foreach(t test_atlas test_stochastic_mpi)
    target_compile_definitions(${t} PRIVATE OVM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endforeach()
endif()
if(MPI_CXX_FOUND)
  target_compile_definitions(test_stochastic_mpi PRIVATE OVM_BUILT_WITH_MPI)
endif()

# Every proof executable also runs on the default scenario (label "proof"). Extra arguments
# for one executable: set OVM_PROOF_ARGS_<name> below.
set(OVM_PROOF_ARGS_check-stochastic --paths 2000)
set(OVM_PROOF_ARGS_certify-sharpness --rel-tol 1e-3 --figure-points 6)
set(OVM_PROOF_ARGS_check-atlas --atlas ${CMAKE_BINARY_DIR}/test-reports/certify-atlas/atlas.json)
set(OVM_PROOF_ARGS_check-rare --eps 0.8,0.4 --dt 2e-3 --particles 30 --replicas 8 --mc-paths 20000 --skip-rate)
foreach(proof ${OVM_PROOF_TARGETS})
  add_test(NAME proof.${proof}.default
    COMMAND ${proof} --scenario ${CMAKE_SOURCE_DIR}/scenarios/default.json
            --out ${CMAKE_BINARY_DIR}/test-reports/${proof} --quiet ${OVM_PROOF_ARGS_${proof}})
  set_tests_properties(proof.${proof}.default PROPERTIES LABELS proof)
endforeach()
set_tests_properties(proof.certify-atlas.default PROPERTIES FIXTURES_SETUP atlas_default)
set_tests_properties(proof.check-atlas.default PROPERTIES FIXTURES_REQUIRED atlas_default)

# The installed package and the examples built against it (label "package").
add_test(NAME package.examples
  COMMAND ${CMAKE_COMMAND} -DBIN=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
set_tests_properties(package.examples PROPERTIES LABELS package TIMEOUT 600)
