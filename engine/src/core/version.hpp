#pragma once
// The engine's version and the commit it was built from ("-dirty" when the engine's sources
// differed from it), for --version, snapshots, run summaries and restart files. Defined in the
// version.cpp the build generates (engine/cmake/write_version.cmake), so that a new commit
// recompiles that one file.
namespace arena {

const char* engine_version();  // the project version of CMakeLists.txt
const char* git_commit();

}  // namespace arena
