#pragma once
// report.html: one self-contained page per run folder (no script, no network) with the run's
// summary.json as a table (every scalar, by its key path) and every figure (*.svg) inlined, so a
// browser opened on the folder shows the result at a glance. Written by finishRunFolder()
// (run_folder.hpp) after the command, before the manifest. docs/outputs.md.
#include <string>

namespace bruce::app {

/// The page's text for the folder `dir` (reads dir/summary.json and dir/*.svg).
std::string runReportHtml(const std::string& dir, const std::string& command);

}  // namespace bruce::app
