// bruce campaign collect: the table is the same, CSV and HDF5 byte for byte, whatever order the cases
// ran in and however often one was re-run; its cells are the summaries' values (read back from the
// HDF5 file with libhdf5 itself), timings are left out, and the map's boundary is the stand-in
// command's known threshold (campaign_fake_command.hpp: it "falls" above an impulse of 1).
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "campaign_fake_command.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace bruce::campaign;

namespace {

const char* kCampaign = R"(name: order
command: push
axes:
  impulse: {from: 0.25, to: 1.5, step: 0.25, unit: N s}
  direction: {from: 0, to: 270, step: 90, unit: deg}
map: {x: direction, y: impulse}
)";

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const Column& column(const Table& t, const std::string& name) {
  for (const auto& c : t.columns)
    if (c.name == name) return c;
  throw std::runtime_error("no column " + name);
}

struct CollectTest : ::testing::Test {
  fs::path dir;
  std::string exe;
  void SetUp() override {
    dir = bruce::test::tempDir("campaign_collect");
    exe = bruce::test::writeFakeCommand(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

}  // namespace

TEST_F(CollectTest, TheTableIsIdenticalWhateverOrderTheCasesRanIn) {
  const Plan a = bruce::test::fakePlan(dir, kCampaign, "a");
  const Plan b = bruce::test::fakePlan(dir, kCampaign, "b");
  ASSERT_EQ(a.cases.size(), 24u);
  const std::string da = (dir / "a").string(), db = (dir / "b").string();
  for (std::size_t i = 0; i < a.cases.size(); ++i)
    ASSERT_EQ(runCase(da, a, i, exe).status, CaseStatus::Finished);
  // b: a shuffled order, a third of the cases first; one case re-run after its folder was removed;
  // the rest on three local workers.
  std::vector<std::size_t> order(b.cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937 rng(20261215);
  std::shuffle(order.begin(), order.end(), rng);
  for (std::size_t k = 0; k < 8; ++k) ASSERT_EQ(runCase(db, b, order[k], exe).status, CaseStatus::Finished);
  fs::remove_all(fs::path(db) / b.cases[order[3]].folder);
  runLocal(db, b, 3, exe, {});
  const Table ta = collectTable(da, a), tb = collectTable(db, b);
  EXPECT_TRUE(ta.missing.empty());
  EXPECT_EQ(ta.rows.size(), 24u);
  EXPECT_EQ(tableCsv(ta), tableCsv(tb));
  EXPECT_EQ(columnsCsv(ta), columnsCsv(tb));
  writeHdf5(ta, a, (dir / "a.h5").string());
  writeHdf5(tb, b, (dir / "b.h5").string());
  EXPECT_TRUE(bytes(dir / "a.h5") == bytes(dir / "b.h5"));  // (a binary diff is no use in a log)
  // The stand-in wrote its PID as wall_time_s: left out, or the tables could not agree.
  for (const auto& c : ta.columns) EXPECT_EQ(c.name.find("wall"), std::string::npos) << c.name;
}

TEST_F(CollectTest, CellsAreTheSummariesValuesWithUnitsAndTheHdf5FileHoldsTheSame) {
  const Plan p = bruce::test::fakePlan(dir, kCampaign);
  const std::string d = (dir / "plan").string();
  runLocal(d, p, 2, exe, {});
  const Table t = collectTable(d, p);
  ASSERT_EQ(t.rows.size(), p.cases.size());
  const Column &value = column(t, "summary.value_m"), &dirc = column(t, "summary.dir_deg"),
               &exit = column(t, "exit_code"), &imp = column(t, "impulse");
  EXPECT_EQ(value.unit, "m");
  EXPECT_EQ(dirc.unit, "deg");
  EXPECT_EQ(imp.unit, "N s");
  EXPECT_EQ(column(t, "summary.nested.list.1").cells[0].text, "2.5");
  EXPECT_EQ(column(t, "summary.nested.flag").cells[0].text, "1");
  EXPECT_FALSE(column(t, "summary.nested.label").numeric);
  // A key whose value is null (a NaN metric) is a column all the same, every cell missing.
  const Column& none = column(t, "summary.nested.none");
  EXPECT_TRUE(std::none_of(none.cells.begin(), none.cells.end(), [](const Cell& c) { return c.present; }));
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const Case& k = p.cases[t.rows[r]];
    EXPECT_EQ(value.cells[r].number, std::stod(k.values[0]));
    EXPECT_EQ(exit.cells[r].text, std::stod(k.values[0]) > 1.0 ? "1" : "0");
  }
  // The CSV: a header with units, one line per case, a quoted text cell.
  const std::string csv = tableCsv(t);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), 1 + p.cases.size());
  EXPECT_EQ(csv.rfind("case,seed,folder,impulse[N s],direction[deg],exit_code,summary.command,", 0), 0u);
  EXPECT_NE(csv.find(",\"a,b\","), std::string::npos);

  const std::string h5 = (dir / "table.h5").string();
  writeHdf5(t, p, h5);
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, "/cases/summary.value_m", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  std::vector<double> v(t.rows.size());
  ASSERT_GE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  for (std::size_t r = 0; r < v.size(); ++r) EXPECT_EQ(v[r], std::stod(p.cases[t.rows[r]].values[0]));
  const hid_t at = H5Aopen(ds, "units", H5P_DEFAULT);
  ASSERT_GE(at, 0);
  const hid_t ty = H5Aget_type(at);
  std::string units(H5Tget_size(ty), '\0');
  ASSERT_GE(H5Aread(at, ty, units.data()), 0);
  EXPECT_EQ(units, "m");
  H5Tclose(ty);
  H5Aclose(at);
  H5Dclose(ds);
  H5Fclose(f);
}

TEST_F(CollectTest, TheMapIsTheLargestImpulseBelowTheFirstFall) {
  const Plan p = bruce::test::fakePlan(dir, kCampaign);
  const std::string d = (dir / "plan").string();
  runLocal(d, p, 2, exe, {});
  const auto m = largestRecovered(p, collectTable(d, p));
  ASSERT_EQ(m.size(), 4u);  // one point per direction
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(m[i].x, 90.0 * static_cast<double>(i));
    EXPECT_EQ(m[i].largest_ok, 1.0);  // the stand-in falls above 1
    EXPECT_EQ(m[i].first_failure, 1.25);
    EXPECT_EQ(m[i].cases, 6u);
  }
  EXPECT_EQ(mapCsv(p, m).substr(0, mapCsv(p, m).find('\n')),
            "series,direction[deg],largest_recovered_impulse[N s],first_failure_impulse[N s],cases");
}

TEST_F(CollectTest, AValueMapDrawsASummaryColumnAgainstAnAxis) {
  // The stand-in writes value_m = impulse and dir_deg = direction: the value map of value_m against
  // direction, per impulse series, is the impulse itself at every point (one case per point), and
  // without a series the mean over the impulses of each direction.
  const Plan p =
      bruce::test::fakePlan(dir,
                            "command: push\naxes:\n  impulse: [0.5, 2]\n  direction: [0, 90, 180]\n"
                            "map: {x: direction, y: summary.value_m, series: impulse}\n");
  ASSERT_TRUE(p.campaign.map.valueMap());
  const std::string d = (dir / "plan").string();
  runLocal(d, p, 2, exe, {});
  const Table t = collectTable(d, p);
  const auto m = largestRecovered(p, t);
  ASSERT_EQ(m.size(), 6u);
  for (const auto& pt : m) {
    EXPECT_EQ(pt.largest_ok, std::stod(pt.series))
        << pt.series << " " << pt.x;  // a fall (2 > 1) is a value too
    EXPECT_EQ(pt.cases, 1u);
  }
  EXPECT_EQ(mapCsv(p, m).rfind("impulse,direction,summary.value_m,cases\n", 0), 0u);
  Plan q = p;
  q.campaign.map.series.clear();
  const auto mean = largestRecovered(q, t);
  ASSERT_EQ(mean.size(), 3u);
  for (const auto& pt : mean) EXPECT_EQ(pt.largest_ok, 1.25);
  // y must be an axis or a summary column.
  const fs::path f = dir / "bad.yaml";
  std::ofstream(f) << "command: push\naxes: {impulse: [1]}\nmap: {x: impulse, y: value_m}\n";
  EXPECT_THROW(loadCampaign(f.string(), bruce::test::anyValueOption), bruce::InputError);
}
