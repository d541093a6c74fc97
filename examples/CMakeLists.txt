# Two programs that use an installed ovmcert from their own build:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(ovmcert_examples LANGUAGES CXX)
find_package(ovmcert 0.1 REQUIRED)
foreach(name enclose_constant own_claim)
  add_executable(${name} ${name}.cpp)
  # ovmcert::ovm carries the include paths, C++20 and the soundness flags.
  target_link_libraries(${name} PRIVATE ovmcert::ovm)
endforeach()
