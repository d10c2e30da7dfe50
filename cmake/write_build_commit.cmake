# Writes OUT, a C++ source holding the git commit of SOURCE_DIR and whether its tracked files
# differ from it, at every build (experiments/CMakeLists.txt runs it before nsr_experiments is
# compiled). The file is rewritten only when they changed, so a build after a commit relinks
# with the new commit and a build without one rebuilds nothing.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
  set(dirty "false")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE status ERROR_QUIET)
  if(status STREQUAL "")
    set(dirty "false")
  else()
    set(dirty "true")
  endif()
endif()
set(content "// Generated at build time by cmake/write_build_commit.cmake: do not edit.
#include \"experiments/build_info.h\"

namespace nsr::experiments {
const char* const kBuildCommit = \"${commit}\";
const bool kBuildDirty = ${dirty};
}  // namespace nsr::experiments
")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUT}" "${content}")
endif()
