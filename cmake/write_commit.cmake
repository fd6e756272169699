# Writes OUT, a header naming the source tree's commit (git describe
# --always --dirty, "unknown" outside a git checkout), and touches it only
# when the text changes, so that only the file including it recompiles.
# Run at every build (app/CMakeLists.txt), not at configure time, so that
# a commit made after configuring is still named.
set(commit "unknown")
find_program(GIT_PROGRAM git)
if(GIT_PROGRAM)
  execute_process(COMMAND ${GIT_PROGRAM} -C ${SOURCE_DIR} describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND described)
    set(commit "${described}")
  endif()
endif()
set(text "#pragma once\n// Generated at build time by cmake/write_commit.cmake.\nnamespace cvd::build {\ninline constexpr const char* commit = \"${commit}\";\n}  // namespace cvd::build\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
