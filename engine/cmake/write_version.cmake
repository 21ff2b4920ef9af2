# Writes OUT (version.cpp) from IN with the commit of SOURCE_DIR, "-dirty" when the engine's
# sources differ from it; run at every build. configure_file leaves OUT untouched when its text
# is unchanged, so only a new commit (or a change of the dirty flag) recompiles that one file.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE ARENA_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ARENA_GIT_COMMIT)
  set(ARENA_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git status --porcelain -- engine CMakeLists.txt WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(changes)
    string(APPEND ARENA_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
