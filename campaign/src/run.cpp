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

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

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

bool isOutcome(const Plan& p, int exit_code) {
  const auto& codes = p.campaign.outcome_exit_codes;
  return std::find(codes.begin(), codes.end(), exit_code) != codes.end();
}

std::string currentExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the bruce binary (/proc/self/exe)");
  return p.string();
}

bool caseFinished(const std::string& dir, const Plan& p, std::size_t index) {
  return fs::exists(fs::path(dir) / p.cases.at(index).folder / "case.json");
}

namespace {

InProcessCommand g_in_process = nullptr;

// A case started: its child process and where it writes.
struct Launched {
  bool started = false;
  CaseResult early;  // when not started: the result (finished before, or could not start)
  pid_t pid = -1;
  fs::path final_dir, cases_dir, stage;
  std::string leaf, host, out_log, err_log;
  std::chrono::steady_clock::time_point t0;
};

Launched launch(const std::string& dir, const Plan& p, std::size_t index, const std::string& exe) {
  Launched l;
  CaseResult& r = l.early;
  if (index >= p.cases.size())
    throw InputError("", "--case",
                     fmt::format("case {} is not in the plan (0 to {})", index, p.cases.size() - 1));
  const Case& k = p.cases[index];
  l.final_dir = fs::path(dir) / k.folder;
  if (fs::exists(l.final_dir / "case.json")) {
    r.status = CaseStatus::AlreadyFinished;
    r.exit_code = 0;
    return l;
  }
  l.cases_dir = l.final_dir.parent_path();
  l.leaf = l.final_dir.filename().string();
  l.host = hostName();
  std::error_code ec;
  fs::create_directories(l.cases_dir, ec);
  removeStaleStages(l.cases_dir, l.leaf, l.host);
  l.stage = l.cases_dir / fmt::format(".{}.{}.{}.tmp", l.leaf, l.host, ::getpid());
  fs::remove_all(l.stage, ec);
  if (!fs::create_directory(l.stage, ec))
    throw InputError(l.stage.string(), "", "cannot create the staging folder");

  std::vector<std::string> args = {exe};
  for (std::string a : k.args) {
    if (a.rfind(kCampaignDirToken, 0) == 0) a = dir + a.substr(std::strlen(kCampaignDirToken));
    args.push_back(a);
  }
  args.insert(args.end(), {"--out", l.stage.string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The logs beside the staging folder while the command runs (its --out must start empty), moved
  // into it once the command exited.
  l.out_log = l.stage.string() + ".stdout";
  l.err_log = l.stage.string() + ".stderr";
  const pid_t parent = ::getpid();
  // What this process buffered must not be written a second time by an in-process child.
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const InProcessCommand in_process = g_in_process;
  l.t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child dies with the runner (PDEATHSIG), so a runner killed mid-case leaves no orphan
    // writing into a staging folder. Until exec (or the in-process command) only async-signal-safe calls.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int o = ::open(l.out_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(l.err_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) ::_exit(127);
    if (in_process) {
      // The same binary, already loaded: run the command line here (runLocal forks from one thread
      // only, so no lock of another thread is held in this copy).
      const int rc = in_process(static_cast<int>(args.size()), argv.data());
      std::cout.flush();
      std::cerr.flush();
      std::fflush(nullptr);
      ::_exit(rc);
    }
    ::execve(exe.c_str(), argv.data(), environ);
    ::_exit(127);
  }
  if (pid < 0) {
    fs::remove_all(l.stage, ec);
    fs::remove(l.out_log, ec);
    fs::remove(l.err_log, ec);
    r.message = fmt::format("cannot start {}: {}", exe, std::strerror(errno));
    return l;
  }
  l.pid = pid;
  l.started = true;
  return l;
}

CaseResult finish(const Plan& p, std::size_t index, const Launched& l, int status) {
  CaseResult r;
  const Case& k = p.cases[index];
  std::error_code ec;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - l.t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  fs::rename(l.out_log, l.stage / "stdout.txt", ec);
  fs::rename(l.err_log, l.stage / "stderr.txt", ec);
  auto keepFailure = [&](const std::string& what) {
    // The failed attempt's folder, for its log: hidden (collect never reads it), replaced by the next.
    const fs::path failed = l.cases_dir / fmt::format(".{}.failed", l.leaf);
    fs::remove_all(failed, ec);
    fs::rename(l.stage, failed, ec);
    if (ec) fs::remove_all(l.stage, ec);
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
  if (!isOutcome(p, r.exit_code)) {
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
  j["host"] = l.host;
  writeFileAtomic((l.stage / "case.json").string(), j.dump(1) + "\n");
  fs::rename(l.stage, l.final_dir, ec);
  if (ec) {
    // Another attempt of the same case finished first (a re-submission racing this one).
    fs::remove_all(l.stage, ec);
    if (fs::exists(l.final_dir / "case.json")) {
      r.status = CaseStatus::AlreadyFinished;
      return r;
    }
    r.message = fmt::format("case {}: cannot move the finished case into {}", index, l.final_dir.string());
    return r;
  }
  r.status = CaseStatus::Finished;
  return r;
}

int waitFor(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

void setInProcessCommand(InProcessCommand command) { g_in_process = command; }

CaseResult runCase(const std::string& dir, const Plan& p, std::size_t index, const std::string& exe) {
  const Launched l = launch(dir, p, index, exe);
  if (!l.started) return l.early;
  return finish(p, index, l, waitFor(l.pid));
}

std::vector<CaseResult> runLocal(const std::string& dir, const Plan& p, int jobs, const std::string& exe,
                                 const std::function<void(std::size_t, const CaseResult&)>& progress) {
  // One thread: up to `jobs` children at a time, each finished as it exits (waitpid on its pid set).
  std::vector<CaseResult> results(p.cases.size());
  std::map<pid_t, std::pair<std::size_t, Launched>> running;
  std::size_t next = 0;
  auto done = [&](std::size_t i, const CaseResult& r) {
    results[i] = r;
    if (progress) progress(i, r);
  };
  while (next < p.cases.size() || !running.empty()) {
    while (static_cast<int>(running.size()) < std::max(1, jobs) && next < p.cases.size()) {
      const std::size_t i = next++;
      try {
        Launched l = launch(dir, p, i, exe);
        if (l.started)
          running.emplace(l.pid, std::make_pair(i, std::move(l)));
        else
          done(i, l.early);
      } catch (const std::exception& e) {
        CaseResult r;
        r.message = e.what();
        done(i, r);
      }
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      // No child left to wait for (someone else reaped ours): report them as failed.
      for (auto& [q, run] : running) {
        CaseResult r;
        r.message = fmt::format("case {}: lost its child process", run.first);
        done(run.first, r);
      }
      running.clear();
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of the cases
    CaseResult r;
    try {
      r = finish(p, it->second.first, it->second.second, status);
    } catch (const std::exception& e) {
      r.message = e.what();
    }
    const std::size_t i = it->second.first;
    running.erase(it);
    done(i, r);
  }
  return results;
}

}  // namespace bruce::campaign
