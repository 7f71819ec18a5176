#pragma once
// A stand-in for the bruce binary in the campaign runner's tests: a shell script that takes a case's
// command line (push --impulse X --direction Y --out DIR), writes DIR/summary.json from its values
// and exits 1 ("fell") when the impulse is above 1, like push. Its behaviour is the test's truth,
// independent of the runner: it appends every invocation to $FAKE_LOG, sleeps $FAKE_SLEEP seconds
// first when set, exits 2 for the impulse "bad" and kills itself (SIGSEGV) for "crash". Its
// wall_time_s is its PID, different on every run (collect must leave timings out).
#include "bruce/campaign/campaign.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace bruce::test {

inline std::string writeFakeCommand(const std::filesystem::path& dir) {
  const std::filesystem::path p = dir / "fake-bruce.sh";
  std::ofstream(p) << R"(#!/bin/sh
out=""; imp=""; dir=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift ;;
    --impulse) imp=$2; shift ;;
    --direction) dir=$2; shift ;;
  esac
  shift
done
[ -n "$FAKE_LOG" ] && echo "$imp $dir" >> "$FAKE_LOG"
[ -n "$FAKE_SLEEP" ] && sleep "$FAKE_SLEEP"
case "$imp" in
  bad) echo "bruce: error: '--impulse': bad value" >&2; exit 2 ;;
  crash) kill -SEGV $$ ;;
esac
printf '{"command": "push", "value_m": %s, "dir_deg": %s, "wall_time_s": %s, "nested": {"list": [1, 2.5], "flag": true, "none": null, "label": "a,b"}}\n' "$imp" "$dir" "$$" > "$out/summary.json"
awk "BEGIN { exit ($imp > 1.0) }"
)";
  ::chmod(p.c_str(), 0755);
  return p.string();
}

/// Every option takes a value.
inline campaign::OptionKind anyValueOption(const std::string&, const std::string&) {
  return campaign::OptionKind::Value;
}

/// A plan of `text` (written to `dir`/campaign.yaml) in `dir`/`sub`.
inline campaign::Plan fakePlan(const std::filesystem::path& dir, const std::string& text,
                               const std::string& sub = "plan") {
  const std::filesystem::path f = dir / "campaign.yaml";
  std::ofstream(f) << text;
  const campaign::Campaign c = campaign::loadCampaign(f.string(), anyValueOption);
  return campaign::writePlan(c, (dir / sub).string(), false,
                             [](const std::vector<std::string>&) { return std::string(); });
}

}  // namespace bruce::test
