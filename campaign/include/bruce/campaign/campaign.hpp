#pragma once
// campaign/: sweeps of one `bruce` command as independent cases (docs/campaigns.md).
//   plan     a campaign file (YAML) -> the case table (DIR/plan.json, DIR/cases.csv)
//   run      one case (or all, on local cores) into DIR/cases/<folder>, atomically: the command runs
//            as a child process of the same binary into a hidden staging folder next to it, renamed
//            into place only when it finished; a finished case is skipped (re-submission resumes)
//   collect  every finished case's summary.json -> one table (CSV + column sheet, HDF5), the map
// The scheduler (Slurm job arrays, GNU parallel, --local) only decides which case runs where.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace bruce::campaign {

/// One axis: a command option and the values the cases take, as passed on the command line.
struct Axis {
  std::string name;  ///< the option, without "--"
  std::string kind;  ///< list | range | uniform | integers
  std::string unit;  ///< "" when the campaign file gives none
  std::vector<std::string> values;
};

/// The optional map: for each `series` value and `x` value, the largest `y` recovered (exit 0)
/// below the first case that was not (the y values sorted ascending).
/// A `y` that names a table column (`summary.<path>`) instead of an axis draws that value against x
/// per series (the mean when several cases share a series and x value): a value map.
struct MapSpec {
  std::string x, y, series, title;
  bool enabled() const { return !x.empty(); }
  bool valueMap() const { return y.rfind("summary.", 0) == 0; }
};

struct Campaign {
  std::string file;         ///< the campaign file read
  std::string fingerprint;  ///< FNV-1a 64 of its text, hex
  std::string name;
  std::string command;     ///< push | verify | train | evaluate | identify | simulate | record
  std::uint64_t seed = 0;  ///< the seed of the random draws and of the per-case seeds
  /// Fixed options in file order: name (without "--") and value; a flag has the value "" (a
  /// false flag is left out).
  std::vector<std::pair<std::string, std::string>> options;
  std::vector<Axis> axes;        ///< the cases are their Cartesian product, the last axis fastest
  std::string case_seed_option;  ///< the option that receives each case's seed ("" = none)
  /// Model error: axes named plant.<key path> ("*" matches every key of a map) are factors on
  /// those numbers of the fixed option `plant` (the base plant.yaml); each case gets its scaled
  /// copy DIR/plants/<case>.yaml as --plant instead.
  std::string base_plant;
  std::map<std::string, std::string> units;  ///< units of fixed options (for the table)
  MapSpec map;
  /// The command's exit codes that are results, not failures (default 0 and 1: push's 1 = a
  /// controller fell). A generated plan may add others (verify --sweep: 3, an integration failure,
  /// is one point of the sweep).
  std::vector<int> outcome_exit_codes = {0, 1};
};

/// What a command accepts, asked of the CLI itself (apps/bruce/cmd_campaign.cpp).
enum class OptionKind { Unknown, Flag, Value };
using OptionLookup = std::function<OptionKind(const std::string& command, const std::string& option)>;
/// Parses a whole command line (arguments after the program name, with a dummy --out) without
/// running it; returns "" when it parses, else the parser's message.
using ArgumentCheck = std::function<std::string(const std::vector<std::string>& args)>;

/// Reads and validates a campaign file; throws bruce::InputError naming the file and the key.
Campaign loadCampaign(const std::string& path, const OptionLookup& lookup);

struct Case {
  std::size_t index = 0;
  std::uint64_t seed = 0;           ///< derived from the campaign seed and the index (splitmix64)
  std::string folder;               ///< relative to the campaign folder: cases/cNNNN
  std::vector<std::string> values;  ///< one per axis
  std::vector<std::string> args;    ///< the command line after the program name, without --out
};

/// Whether an axis is a model-error factor (plant.<key path>).
bool isPlantAxis(const std::string& axis);
/// The text of `base` (a plant.yaml) with every number at each key path multiplied by its factor.
/// Throws InputError(base, path) when a path matches no number.
std::string scaledPlant(const std::string& base, const std::vector<std::pair<std::string, double>>& factors);
/// Stands for the campaign folder in a case's command line (runCase substitutes it).
inline constexpr const char* kCampaignDirToken = "{campaign}";

/// The cases of a campaign, in order (deterministic: same file, same cases, bit for bit).
std::vector<Case> expandCases(const Campaign& c);

/// A planned campaign, as run and collect read it back from DIR/plan.json.
struct Plan {
  Campaign campaign;
  std::vector<Case> cases;
};

/// Writes DIR/plan.json, DIR/cases.csv and a copy of the campaign file (DIR/campaign.yaml). DIR must
/// be absent or empty unless `overwrite` (then only a previous plan's folder may be replaced).
/// Every case's command line is parsed by `check` first: a bad value exits 2 before anything is written.
Plan writePlan(const Campaign& c, const std::string& dir, bool overwrite, const ArgumentCheck& check);
/// The same for a plan whose cases were built by the caller (a command's own sweep: verify --sweep,
/// push --max-impulse) instead of expanded from axes: every case's `values` has one entry per axis,
/// its `args` are the command line. A campaign without a file (c.file empty) writes no campaign.yaml.
Plan writePlan(const Plan& p, const std::string& dir, bool overwrite, const ArgumentCheck& check);
/// Rewrites DIR/plan.json and DIR/cases.csv of an existing plan folder (cases appended while it
/// runs: a bisection's probes); the finished cases stay.
void updatePlan(const Plan& p, const std::string& dir);
/// Reads DIR/plan.json (InputError naming the file when absent or malformed).
Plan readPlan(const std::string& dir);
/// What one array task needs: the plan's header and case `index` alone (DIR/cases.jsonl, one case a
/// line), so a task of a 10,000-case campaign does not parse the whole plan; the other entries of
/// `cases` are empty (only their count is right). Falls back to readPlan for a plan without it.
Plan readPlanForCase(const std::string& dir, std::size_t index);
/// The case table as CSV: case, seed, folder, then one column per axis.
std::string casesCsv(const Plan& p);

// ---- run -------------------------------------------------------------------------------------
enum class CaseStatus { Finished, AlreadyFinished, Failed };
struct CaseResult {
  CaseStatus status = CaseStatus::Failed;
  int exit_code = -1;   ///< the command's exit code (-1: killed by a signal)
  int signal = 0;       ///< the signal that ended it, if any
  double wall_s = 0;    ///< wall time of the child process
  std::string message;  ///< for a failure: what happened (and where its log was kept)
};
/// The exit codes of a command that are results, not failures (push: 1 = a controller fell).
bool isOutcome(int exit_code);
/// The same for a plan's own list (Campaign::outcome_exit_codes).
bool isOutcome(const Plan& p, int exit_code);
/// The bruce binary running now (/proc/self/exe), the program of runCase.
std::string currentExecutable();
/// Whether case `index` finished (its folder holds case.json).
bool caseFinished(const std::string& dir, const Plan& p, std::size_t index);
/// Runs case `index` of the plan in DIR with the program `exe` (the bruce binary) as a child process.
CaseResult runCase(const std::string& dir, const Plan& p, std::size_t index, const std::string& exe);
/// The command line of the binary as a function (argc, argv with argv[0] the program): when set, a
/// case's child process runs it in the forked copy of this process instead of exec'ing `exe` again,
/// which saves the child's start-up (loading and relocating the shared libraries: BENCHMARKS.md,
/// "Campaign throughput"). Outputs, logs, exit codes and the isolation of a child process stay.
/// Set by the bruce binary; tests that run a fake command leave it unset (exec).
using InProcessCommand = int (*)(int argc, char** argv);
void setInProcessCommand(InProcessCommand command);
/// Every case not finished yet, `jobs` at a time (one thread, one child process per running case); `progress`
/// (may be empty) after each case. Returns the results by case index (AlreadyFinished for the skipped ones).
std::vector<CaseResult> runLocal(const std::string& dir, const Plan& p, int jobs, const std::string& exe,
                                 const std::function<void(std::size_t, const CaseResult&)>& progress);

// ---- collect ---------------------------------------------------------------------------------
struct Cell {
  bool present = false;
  bool numeric = false;
  double number = 0;
  std::string text;  ///< as written to the CSV
};
struct Column {
  std::string name, unit, provenance;
  bool numeric = true;  ///< every present cell is a number (HDF5 float64; else strings)
  std::vector<Cell> cells;
};
struct Table {
  std::vector<Column> columns;
  std::vector<std::size_t> rows;     ///< the case index of each row (ascending)
  std::vector<std::size_t> missing;  ///< planned cases not finished
};
/// Every finished case of the plan, one row each in case order; columns: the case table's, the
/// command's exit code, then every leaf of summary.json (objects flattened with '.', arrays with
/// '.N'), their union sorted by name; wall-clock timings (keys containing "wall") are left out so
/// the table depends on the inputs only.
Table collectTable(const std::string& dir, const Plan& p);
/// The table as CSV (header "name[unit]" like the project's CSVs).
std::string tableCsv(const Table& t);
/// One row per column: name, unit, provenance.
std::string columnsCsv(const Table& t);
/// The table as HDF5: one dataset per column under /cases (float64 or UTF-8 strings) with the
/// attributes units and provenance, the column order and the campaign's provenance on the root.
void writeHdf5(const Table& t, const Plan& p, const std::string& path);

struct MapPoint {
  std::string series;
  double x = 0;
  double largest_ok = 0;     ///< NaN when even the smallest y failed (a value map: the value, NaN if none)
  double first_failure = 0;  ///< NaN when every y recovered
  std::size_t cases = 0;     ///< finished cases in this (series, x) group
};
/// The map of the plan's MapSpec over the table (empty when the plan has none).
std::vector<MapPoint> largestRecovered(const Plan& p, const Table& t);
std::string mapCsv(const Plan& p, const std::vector<MapPoint>& m);

/// FNV-1a 64 of a text, 16 hex digits.
std::string fnv1a64Hex(const std::string& text);
/// splitmix64 (Steele, Lea, Flood 2014): the generator of the draws and the per-case seeds.
std::uint64_t splitmix64(std::uint64_t& state);

}  // namespace bruce::campaign
