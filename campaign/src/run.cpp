// One case into its own folder, atomically (docs/campaigns.md, "Running cases").
// The case's command runs as a child process of the same binary (fork + exec) into a hidden
// staging folder next to the final one (cases/.cNNNN.HOST.PID.tmp); the runner writes case.json
// into it last and renames it into place. A case killed at any point leaves only a hidden
// staging folder, which collect never reads and the next attempt removes.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

extern char** environ;

namespace fs = std::filesystem;

namespace bruce::campaign {

namespace {

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "host";
  std::string h(buf);
  for (char& c : h)
    if (c == '/' || c == '.') c = '_';
  return h;
}

// Staging folders of this case that no live process on this host owns any more.
void removeStaleStages(const fs::path& cases_dir, const std::string& leaf, const std::string& host) {
  std::error_code ec;
  const std::string prefix = "." + leaf + ".";
  for (const auto& e : fs::directory_iterator(cases_dir, ec)) {
    const std::string n = e.path().filename().string();
    std::string stem = n;
    for (const char* log : {".stdout", ".stderr"})
      if (stem.size() > std::strlen(log) &&
          stem.compare(stem.size() - std::strlen(log), std::strlen(log), log) == 0)
        stem.resize(stem.size() - std::strlen(log));
    if (stem.rfind(prefix, 0) != 0 || stem.size() < 4 || stem.substr(stem.size() - 4) != ".tmp") continue;
    const std::string mid = stem.substr(prefix.size(), stem.size() - prefix.size() - 4);  // HOST.PID
    const auto dot = mid.rfind('.');
    if (dot == std::string::npos || mid.substr(0, dot) != host) continue;  // another machine's
    const long pid = std::strtol(mid.c_str() + dot + 1, nullptr, 10);
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) continue;  // still running
    fs::remove_all(e.path(), ec);
  }
}

}  // namespace

bool isOutcome(int exit_code) { return exit_code == 0 || exit_code == 1; }

bool caseFinished(const std::string& dir, const Plan& p, std::size_t index) {
  return fs::exists(fs::path(dir) / p.cases.at(index).folder / "case.json");
}

CaseResult runCase(const std::string& dir, const Plan& p, std::size_t index, const std::string& exe) {
  CaseResult r;
  if (index >= p.cases.size())
    throw InputError("", "--case",
                     fmt::format("case {} is not in the plan (0 to {})", index, p.cases.size() - 1));
  const Case& k = p.cases[index];
  const fs::path final_dir = fs::path(dir) / k.folder;
  if (fs::exists(final_dir / "case.json")) {
    r.status = CaseStatus::AlreadyFinished;
    r.exit_code = 0;
    return r;
  }
  const fs::path cases_dir = final_dir.parent_path();
  const std::string leaf = final_dir.filename().string(), host = hostName();
  std::error_code ec;
  fs::create_directories(cases_dir, ec);
  removeStaleStages(cases_dir, leaf, host);
  const fs::path stage = cases_dir / fmt::format(".{}.{}.{}.tmp", leaf, host, ::getpid());
  fs::remove_all(stage, ec);
  if (!fs::create_directory(stage, ec))
    throw InputError(stage.string(), "", "cannot create the staging folder");

  std::vector<std::string> args = {exe};
  for (std::string a : k.args) {
    if (a.rfind(kCampaignDirToken, 0) == 0) a = dir + a.substr(std::strlen(kCampaignDirToken));
    args.push_back(a);
  }
  args.insert(args.end(), {"--out", stage.string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The logs beside the staging folder while the command runs (its --out must start empty), moved
  // into it once the command exited.
  const std::string out_log = stage.string() + ".stdout", err_log = stage.string() + ".stderr";
  const pid_t parent = ::getpid();
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec. It dies with the runner (PDEATHSIG), so a
    // runner killed mid-case leaves no orphan writing into a staging folder.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int o = ::open(out_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) ::_exit(127);
    ::execve(exe.c_str(), argv.data(), environ);
    ::_exit(127);
  }
  if (pid < 0) {
    fs::remove_all(stage, ec);
    fs::remove(out_log, ec);
    fs::remove(err_log, ec);
    r.message = fmt::format("cannot start {}: {}", exe, std::strerror(errno));
    return r;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  fs::rename(out_log, stage / "stdout.txt", ec);
  fs::rename(err_log, stage / "stderr.txt", ec);
  auto keepFailure = [&](const std::string& what) {
    // The failed attempt's folder, for its log: hidden (collect never reads it), replaced by the next.
    const fs::path failed = cases_dir / fmt::format(".{}.failed", leaf);
    fs::remove_all(failed, ec);
    fs::rename(stage, failed, ec);
    if (ec) fs::remove_all(stage, ec);
    std::ifstream in(failed / "stderr.txt");
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    r.message = what + (last.empty() ? "" : ": " + last) + " (log: " + (failed / "stderr.txt").string() + ")";
  };
  if (r.signal != 0) {
    keepFailure(fmt::format("case {}: killed by signal {}", index, r.signal));
    return r;
  }
  if (!isOutcome(r.exit_code)) {
    keepFailure(fmt::format("case {}: `bruce {}` exited {}", index, p.campaign.command, r.exit_code));
    return r;
  }
  nlohmann::ordered_json j;
  j["case"] = k.index;
  j["seed"] = k.seed;
  j["folder"] = k.folder;
  j["command"] = p.campaign.command;
  j["args"] = k.args;
  j["exit_code"] = r.exit_code;
  j["wall_time_s"] = r.wall_s;
  j["host"] = host;
  writeFileAtomic((stage / "case.json").string(), j.dump(1) + "\n");
  fs::rename(stage, final_dir, ec);
  if (ec) {
    // Another attempt of the same case finished first (a re-submission racing this one).
    fs::remove_all(stage, ec);
    if (fs::exists(final_dir / "case.json")) {
      r.status = CaseStatus::AlreadyFinished;
      return r;
    }
    r.message = fmt::format("case {}: cannot move the finished case into {}", index, final_dir.string());
    return r;
  }
  r.status = CaseStatus::Finished;
  return r;
}

std::vector<CaseResult> runLocal(const std::string& dir, const Plan& p, int jobs, const std::string& exe,
                                 const std::function<void(std::size_t, const CaseResult&)>& progress) {
  std::vector<CaseResult> results(p.cases.size());
  std::atomic<std::size_t> next{0};
  std::mutex m;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= p.cases.size()) return;
      CaseResult r;
      try {
        r = runCase(dir, p, i, exe);
      } catch (const std::exception& e) {
        r.message = e.what();
      }
      std::lock_guard<std::mutex> lock(m);
      results[i] = r;
      if (progress) progress(i, r);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return results;
}

}  // namespace bruce::campaign
