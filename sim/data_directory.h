#pragma once
// Where nsr-bullet's data lives: robots/ (the Fetch URDF) and meshes/, and for the nsr program
// experiments/ (the paper's configs and profiles, the plot script). It is looked for, in this
// order:
//   1. $NSR_BULLET_DATA_DIR, when set (it must hold robots/fetch.urdf);
//   2. an installed share/nsr-bullet/ above the file that holds the code (the nsr program,
//      the Python module): <prefix>/share/nsr-bullet for <prefix>/bin/nsr or
//      <prefix>/lib/python3/dist-packages/nsr_bullet/_core.so, wherever <prefix> was moved;
//   3. the source tree the build was made from (compiled in), for the build tree.
// A program of one's own linked to the installed libraries is found in step 2 only when it
// lies under the prefix; elsewhere it is given the data by NSR_BULLET_DATA_DIR.

#include <filesystem>

namespace nsr::sim {

// The name of the environment variable of step 1.
inline constexpr const char* kDataDirectoryVariable = "NSR_BULLET_DATA_DIR";

// The data folder (see the file comment). Throws std::runtime_error naming the places it
// looked in when none holds robots/fetch.urdf (or naming $NSR_BULLET_DATA_DIR when that is set
// to a folder without it).
std::filesystem::path data_directory();

}  // namespace nsr::sim
