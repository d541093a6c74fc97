# The installed package works from a user's own build: installs into a fresh prefix, builds
# examples/ against it with find_package(ovmcert) and runs both programs, then compiles one
# of them again with nothing but `pkg-config --cflags --libs ovmcert`.
#   cmake -DBIN=<build dir> -DSRC=<source dir> -P package_test.cmake
set(work ${BIN}/package-test)
set(prefix ${work}/prefix)
file(REMOVE_RECURSE ${work})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BIN} --prefix ${prefix})
foreach(f include/ovm/arithmetic/interval.hpp include/ovm/build_info.hpp lib/libovm.a bin/certify-all
          lib/cmake/ovmcert/ovmcertConfig.cmake lib/pkgconfig/ovmcert.pc)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

run("configure examples" ${CMAKE_COMMAND} -S ${SRC}/examples -B ${work}/build
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run("build examples" ${CMAKE_COMMAND} --build ${work}/build -j 2)
run("enclose_constant" ${work}/build/enclose_constant 1 1 1 1 1 -1)
if(NOT last_output MATCHES "ybar in \\[1\\.985145031234068")
  message(FATAL_ERROR "enclose_constant printed:\n${last_output}")
endif()
run("own_claim" ${work}/build/own_claim)
if(NOT last_output MATCHES "<= 1.001 is proved" OR NOT last_output MATCHES "<= 0.99 is refuted")
  message(FATAL_ERROR "own_claim printed:\n${last_output}")
endif()

set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
run("pkg-config" pkg-config --cflags --libs ovmcert)
string(STRIP "${last_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run("compile with pkg-config flags" c++ -O1 ${SRC}/examples/own_claim.cpp ${flags}
    -o ${work}/own_claim_pc)
run("own_claim (pkg-config build)" ${work}/own_claim_pc)
message(STATUS "package test passed")
