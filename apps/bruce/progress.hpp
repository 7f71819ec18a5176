#pragma once
// Progress of a long command on stderr. On a terminal one line is redrawn in place; with
// --progress (every command has it) plain lines are printed instead, one per 10 % of the work,
// each with the elapsed wall time and an estimate of the time left, so a batch log (Slurm, CI)
// shows how far a run is. Neither mode touches stdout or the outputs.
#include <chrono>
#include <string>

namespace bruce::app {

/// Set once by main() from --progress.
void setPlainProgress(bool on);
bool plainProgress();

class Progress {
 public:
  /// `label` starts every line ("simulate"); `total` is the amount of work in the unit of update()
  /// (simulated seconds, trials, joints), `unit` its name in the line ("s" or "").
  Progress(std::string label, double total, std::string unit = "");
  /// `done` of `total` is finished; `what` names the current item (optional).
  void update(double done, const std::string& what = "");
  /// The total when it is known only once the work started.
  void setTotal(double total) { total_ = total; }
  /// Ends the redrawn terminal line (no-op for plain lines). Called by the destructor too.
  void finish();
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

 private:
  std::string label_, unit_;
  double total_;
  bool tty_, plain_, open_line_ = false;
  int last_step_ = -1;
  std::chrono::steady_clock::time_point start_;
};

/// "12 s", "3 min 05 s", "1 h 02 min" (the time-left field of a progress line).
std::string formatDuration(double seconds);

}  // namespace bruce::app
