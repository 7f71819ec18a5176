#pragma once
// Where the bundled data (data/bruce/*, data/configs/*, data/logs/* in the source tree; installed
// into P/share/bruce) is found, whatever the current directory. Every default path of the CLI and
// of the run configuration goes through dataPath(); a path a user gives is taken as given.
//
// The data root is the first of:
//   1. $BRUCE_DATA_DIR, when set and not empty (the folder holding bruce/, configs/, logs/);
//   2. the installed share folder next to the executable (P/bin/bruce -> P/share/bruce), so an
//      installed prefix works wherever it is moved;
//   3. the source tree's data/ when the executable is in this build tree (build/bin/bruce);
//   4. the share folder of the configured install prefix (CMAKE_INSTALL_PREFIX);
//   5. data/ in the current directory (the behaviour before the resolver).
// docs/install.md, "Where the data is found".
#include <string>

namespace bruce {

/// The data root chosen by the rules above (a folder; absolute unless rule 5 applied).
std::string dataRoot();
/// The bundled file `relative` (e.g. "bruce/plant.yaml") under dataRoot(). The result is written
/// relative to the current directory when it lies below it (so the paths recorded in outputs read
/// the same as before when running from the source folder), absolute otherwise.
std::string dataPath(const std::string& relative);
/// Where dataRoot() came from: "BRUCE_DATA_DIR", "installed", "build tree", "install prefix" or
/// "current directory" (for --help and error messages).
std::string dataRootSource();

}  // namespace bruce
