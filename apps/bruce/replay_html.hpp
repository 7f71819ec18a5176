#pragma once
// replay.html of `bruce view --html`: one self-contained page (HTML, CSS and a small canvas
// renderer of its own, no library, nothing fetched) with the run's frames embedded as JSON.
// Controls: play/pause (space), speed, time slider, trial; drag to turn the view, wheel to zoom.
// The URL fragment sets the start: replay.html#t=1.5&trial=1&paused&az=30&el=20.
#include <string>

namespace bruce::app {

/// The page around `data_json` ({"version", "run", "replays": [{name, links, parents, frames}]};
/// frame = [t, [link xyz...], [com xyz], [zmp xy] | null, [contact x y z fz] x 4, [push p f] | null]).
std::string replayHtml(const std::string& data_json);

}  // namespace bruce::app
