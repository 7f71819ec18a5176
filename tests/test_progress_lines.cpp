// --progress (apps/bruce/progress.hpp): plain lines on stderr for batch logs, one per 10 % of the
// work, each with the elapsed time and the time left; they go to stderr only, so stdout and the
// outputs are those of the same run without the flag.
#include "bruce/common/atomic_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

using bruce::test::Result;
using bruce::test::run;

namespace {

// The progress lines of `label` in a command's merged output, in order.
std::vector<std::string> progressLines(const std::string& out, const std::string& label) {
  std::vector<std::string> lines;
  const std::regex head("^" + label + R"(: +\d+% \()");  // "train:  50% (2 of 4, ..."
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);)
    if (std::regex_search(l, head)) lines.push_back(l);
  return lines;
}

// The percentages of the lines: non-decreasing, ending at 100, each line with elapsed and left.
void expectMonotoneToTheEnd(const std::vector<std::string>& lines) {
  ASSERT_FALSE(lines.empty());
  const std::regex re(R"(^\w+: +(\d+)% \(.*\), .* elapsed, .* left$)");
  int last = -1;
  for (const auto& l : lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, re)) << l;
    const int pct = std::stoi(m[1]);
    EXPECT_GE(pct, last) << l;
    last = pct;
  }
  EXPECT_EQ(last, 100) << lines.back();
}

TEST(ProgressLines, TrainAndEvaluatePrintLinesWithTheTimeLeft) {
  const std::string d = bruce::test::tempDir("progress_train");
  const Result r = run("train --progress --iterations 2 --out " + d + "/train");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto lines = progressLines(r.out, "train");
  expectMonotoneToTheEnd(lines);
  EXPECT_EQ(lines.size(), 3u);  // iterations 0, 1, 2: one line each (every one crosses 10 %)
  EXPECT_NE(lines.back().find("iteration 2 of 2"), std::string::npos) << lines.back();
  // evaluate: settling, the training model, then the plant's trials and the random pushes as one
  // parallel batch (their progress line names both).
  const Result e =
      run("evaluate --progress --compensation " + d + "/train --random-push 1 --out " + d + "/ev");
  ASSERT_EQ(e.code, 0) << e.out;
  const auto ev = progressLines(e.out, "evaluate");
  expectMonotoneToTheEnd(ev);
  EXPECT_NE(e.out.find("on the plant and the random pushes)"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("random push 1/1 at snapshot"), std::string::npos) << e.out;
  // Without the flag and without a terminal: no progress lines (a pipe is not a terminal).
  const Result q = run("train --iterations 0 --out " + d + "/quiet");
  ASSERT_EQ(q.code, 0) << q.out;
  EXPECT_TRUE(progressLines(q.out, "train").empty()) << q.out;
}

}  // namespace
