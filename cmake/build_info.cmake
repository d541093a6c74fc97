# Writes build_info.hpp at every build (only when it changes), so the git commit recorded in
# certificates is the one that was built, not the one that was configured.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE OVM_GIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no
  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE OVM_GIT_DIRTY
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT OVM_GIT)
  set(OVM_GIT "unknown")
elseif(OVM_GIT_DIRTY)
  set(OVM_GIT "${OVM_GIT}-dirty")
endif()
configure_file(${SRC}/cmake/build_info.hpp.in ${OUT} @ONLY)
