// bruce view: replay a run from its states files (states_file.hpp) in Simbody's Visualizer, or
// write replay.html, a self-contained page (its own small canvas renderer, no library, no
// network) that a browser opens from disk. Both draw the robot, the CoM and its ground
// projection, the ZMP, the support polygon of the loaded contact points and the push arrow.
#include "bruce/common/error.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/visualizer.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "replay_html.hpp"
#include "run_folder.hpp"

#include <nlohmann/json.hpp>

#include <fmt/core.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace bruce::app {

namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string dir;
  bool html = false;
  std::string out;     // replay.html path (default RUN_DIR/replay.html)
  double rate = 100;   // frames per second of the page
  double speed = 1;    // Visualizer playback speed
  bool loop = false;   // Visualizer: start again at the end
  double seconds = 0;  // Visualizer: stop after this wall time (0: at the end)
  std::string trial;   // only this states file (name without _states.csv)
};

struct StatesFile {
  std::string path, name, urdf, plant, push_link;
  Eigen::Vector3d push_point = Eigen::Vector3d::Zero();
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int col(const std::string& c) const {
    const auto it = std::find(columns.begin(), columns.end(), c);
    if (it == columns.end()) throw InputError(path, c, "missing column");
    return static_cast<int>(it - columns.begin());
  }
};

std::string resolveNear(const std::string& p, const std::string& dir) {
  if (fs::exists(p)) return p;
  const fs::path rel = fs::path(dir) / fs::path(p).filename();
  return fs::exists(rel) ? rel.string() : p;
}

StatesFile readStates(const std::string& path) {
  StatesFile s;
  s.path = path;
  const std::string fname = fs::path(path).filename().string();
  s.name = fname == "states.csv" ? "run" : fname.substr(0, fname.size() - std::string("_states.csv").size());
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot read the file");
  std::string line;
  if (!std::getline(in, line) || line != "# bruce-states 1")
    throw InputError(path, "", "not a bruce states file (first line \"# bruce-states 1\")");
  while (std::getline(in, line) && line.rfind("# ", 0) == 0) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(2, colon - 2), value = line.substr(colon + 2);
    if (key == "urdf") s.urdf = value;
    if (key == "plant") s.plant = value;
    if (key == "push") {
      std::istringstream ss(value);
      ss >> s.push_link >> s.push_point.x() >> s.push_point.y() >> s.push_point.z();
    }
  }
  if (s.urdf.empty() || s.plant.empty()) throw InputError(path, "urdf / plant", "missing header line");
  {
    std::istringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) s.columns.push_back(c);
  }
  if (s.columns.empty() || s.columns[0] != "t[s]") throw InputError(path, "header", "must start with t[s]");
  long row = 0;
  while (std::getline(in, line)) {
    ++row;
    std::vector<double> v;
    v.reserve(s.columns.size());
    std::size_t pos = 0;
    for (std::size_t c = 0; c < s.columns.size(); ++c) {
      const std::size_t comma = line.find(',', pos);
      const std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      v.push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
      if (comma == std::string::npos && c + 1 < s.columns.size())
        throw InputError(path, "row " + std::to_string(row), "too few columns");
      pos = comma + 1;
    }
    s.rows.push_back(std::move(v));
  }
  if (s.rows.empty()) throw InputError(path, "", "no rows");
  const std::string dir = fs::path(path).parent_path().string();
  s.urdf = resolveNear(s.urdf, dir);
  s.plant = resolveNear(s.plant, dir);
  return s;
}

/// Body-fixed x-y-z Euler angles (the Plant's convention: R = Rx(r) Ry(p) Rz(y)) of a rotation.
Eigen::Vector3d rpyOf(const Eigen::Matrix3d& R) {
  const double p = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  return {std::atan2(-R(1, 2), R(2, 2)), p, std::atan2(-R(0, 1), R(0, 0))};
}

/// Parent link of every link (by name) from the URDF.
std::map<std::string, std::string> linkParents(const std::string& urdf) {
  std::map<std::string, std::string> parent;
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDFFile(urdf);
  if (!m) throw InputError(urdf, "", "not a valid URDF");
  for (const auto& [name, j] : m->joints_) parent[j->child_link_name] = j->parent_link_name;
  return parent;
}

/// Poses the plant at row i of the states file and collects what a frame draws.
model::ReplayFrame frameAt(model::Plant& plant, const StatesFile& s, std::size_t i,
                           const std::vector<int>& qcols, const std::map<std::string, int>& link_index) {
  const std::vector<double>& r = s.rows[i];
  const int b = s.col("base_x[m]");
  model::ReplayFrame f;
  f.t = r[0];
  const Eigen::Vector3d pos(r[b], r[b + 1], r[b + 2]);
  Eigen::Quaterniond qt(r[b + 3], r[b + 4], r[b + 5], r[b + 6]);
  qt.normalize();
  Eigen::VectorXd q(plant.numJoints());
  for (int j = 0; j < plant.numJoints(); ++j)
    q[j] = r[static_cast<std::size_t>(qcols[static_cast<std::size_t>(j)])];
  plant.setPose(q, pos, rpyOf(qt.toRotationMatrix()));
  f.joint_pos = q;
  f.base_pos_W = pos;
  f.base_rpy = rpyOf(qt.toRotationMatrix());
  const auto poses = plant.linkPoses();
  for (const auto& l : poses) f.link_pos_W.push_back(l.position_W);
  const int c = s.col("com_x[m]");
  f.com_W = Eigen::Vector3d(r[static_cast<std::size_t>(c)], r[static_cast<std::size_t>(c + 1)],
                            r[static_cast<std::size_t>(c + 2)]);
  f.zmp_valid = std::isfinite(r[static_cast<std::size_t>(c + 3)]);
  if (f.zmp_valid)
    f.zmp_W = Eigen::Vector2d(r[static_cast<std::size_t>(c + 3)], r[static_cast<std::size_t>(c + 4)]);
  const Observation o = plant.makeObservation();
  for (int k = 0; k < kNumContacts; ++k) {
    f.contact_pos_W[static_cast<std::size_t>(k)] = o.contact_pos_W[static_cast<std::size_t>(k)];
    f.contact_fz[static_cast<std::size_t>(k)] = r[static_cast<std::size_t>(c + 5 + k)];
  }
  const int p = s.col("push_fx[N]");
  f.push_force_W = Eigen::Vector3d(r[static_cast<std::size_t>(p)], r[static_cast<std::size_t>(p + 1)],
                                   r[static_cast<std::size_t>(p + 2)]);
  const auto it = link_index.find(s.push_link);
  if (it != link_index.end()) {
    const auto& lp = poses[static_cast<std::size_t>(it->second)];
    f.push_point_W = lp.position_W + lp.R_W * s.push_point;
  }
  return f;
}

struct Replay {
  std::string name;
  std::vector<std::string> links;
  std::vector<int> parents;
  std::vector<model::ReplayFrame> frames;
};

Replay buildReplay(const StatesFile& s, double rate, bool every_row) {
  model::Plant plant(s.urdf, model::loadPlantParams(s.plant));
  Replay rp;
  rp.name = s.name;
  std::vector<int> qcols;
  for (const auto& n : plant.jointNames()) qcols.push_back(s.col("q_" + n + "[rad]"));
  std::map<std::string, int> link_index;
  {
    const auto poses = plant.linkPoses();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      rp.links.push_back(poses[i].name);
      link_index[poses[i].name] = static_cast<int>(i);
    }
  }
  const auto parent = linkParents(s.urdf);
  for (const auto& l : rp.links) {
    const auto it = parent.find(l);
    rp.parents.push_back(it != parent.end() && link_index.count(it->second) ? link_index[it->second] : -1);
  }
  const double dt = s.rows.size() > 1 ? s.rows[1][0] - s.rows[0][0] : 1e-3;
  const std::size_t stride =
      every_row ? 1 : std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(1.0 / (rate * dt))));
  const int p = s.col("push_fx[N]");
  for (std::size_t i = 0; i < s.rows.size(); i += stride) {
    model::ReplayFrame f = frameAt(plant, s, i, qcols, link_index);
    // A push shorter than the frame interval still shows: the largest force inside the interval.
    for (std::size_t k = i; k < std::min(s.rows.size(), i + stride); ++k) {
      const Eigen::Vector3d fk(s.rows[k][static_cast<std::size_t>(p)],
                               s.rows[k][static_cast<std::size_t>(p + 1)],
                               s.rows[k][static_cast<std::size_t>(p + 2)]);
      if (fk.norm() > f.push_force_W.norm()) f.push_force_W = fk;
    }
    rp.frames.push_back(std::move(f));
  }
  return rp;
}

std::vector<std::string> statesFiles(const ViewArgs& a) {
  if (!fs::is_directory(a.dir)) throw InputError(a.dir, "RUN_DIR", "not a folder");
  requireCompleteRun(a.dir, "RUN_DIR");  // not a folder an interrupted run left (run_folder.hpp)
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(a.dir)) {
    const std::string n = e.path().filename().string();
    const bool states =
        n == "states.csv" || (n.size() > 11 && n.compare(n.size() - 11, 11, "_states.csv") == 0);
    if (!states) continue;
    if (!a.trial.empty() && n != a.trial + "_states.csv" && !(a.trial == "run" && n == "states.csv"))
      continue;
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(
        a.dir, a.trial.empty() ? "states.csv" : a.trial + "_states.csv",
        "no states file in the folder (runs of this version write states.csv or trial_*_states.csv)");
  return files;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.5g}", std::abs(v) < 5e-6 ? 0.0 : v);
}

std::string replayJson(const std::vector<Replay>& replays, const std::string& dir) {
  std::string s = "{\"version\":\"" + std::string(kVersion) + "\",\"run\":" + nlohmann::json(dir).dump() +
                  ",\"replays\":[";
  for (std::size_t r = 0; r < replays.size(); ++r) {
    const Replay& rp = replays[r];
    if (r) s += ",";
    s += "{\"name\":" + nlohmann::json(rp.name).dump() + ",\"links\":" + nlohmann::json(rp.links).dump() +
         ",\"parents\":" + nlohmann::json(rp.parents).dump() + ",\"frames\":[";
    for (std::size_t i = 0; i < rp.frames.size(); ++i) {
      const model::ReplayFrame& f = rp.frames[i];
      if (i) s += ",";
      s += "[" + fmt::format("{:.4f}", f.t) + ",[";
      for (std::size_t l = 0; l < f.link_pos_W.size(); ++l)
        s += (l ? "," : "") + num(f.link_pos_W[l].x()) + "," + num(f.link_pos_W[l].y()) + "," +
             num(f.link_pos_W[l].z());
      s += "],[" + num(f.com_W.x()) + "," + num(f.com_W.y()) + "," + num(f.com_W.z()) + "],";
      s += f.zmp_valid ? "[" + num(f.zmp_W.x()) + "," + num(f.zmp_W.y()) + "]" : std::string("null");
      s += ",[";
      for (int k = 0; k < kNumContacts; ++k) {
        const auto& c = f.contact_pos_W[static_cast<std::size_t>(k)];
        s += (k ? "," : "") + num(c.x()) + "," + num(c.y()) + "," + num(c.z()) + "," +
             num(f.contact_fz[static_cast<std::size_t>(k)]);
      }
      s += "],";
      s += f.push_force_W.norm() > 0 ? "[" + num(f.push_point_W.x()) + "," + num(f.push_point_W.y()) + "," +
                                           num(f.push_point_W.z()) + "," + num(f.push_force_W.x()) + "," +
                                           num(f.push_force_W.y()) + "," + num(f.push_force_W.z()) + "]"
                                     : std::string("null");
      s += "]";
    }
    s += "]}";
  }
  return s + "]}";
}

int runView(const ViewArgs& a) {
  const std::vector<std::string> files = statesFiles(a);
  std::vector<StatesFile> states;
  for (const auto& f : files) states.push_back(readStates(f));
  if (a.html) {
    if (!(a.rate > 0 && a.rate <= 1000))
      throw InputError("", "--rate", "must be in (0, 1000] frames per second");
    std::vector<Replay> replays;
    for (const auto& s : states) replays.push_back(buildReplay(s, a.rate, false));
    const std::string out = a.out.empty() ? a.dir + "/replay.html" : a.out;
    writeFileAtomic(out, replayHtml(replayJson(replays, a.dir)));
    std::size_t frames = 0;
    for (const auto& r : replays) frames += r.frames.size();
    std::cout << fmt::format("view: {} replay(s), {} frames at {:g} per second -> {}\n", replays.size(),
                             frames, a.rate, out);
    return 0;
  }
  if (!(a.speed > 0)) throw InputError("", "--speed", "must be positive");
  // Debian's libSimTKsimbody looks for "simbody-visualizer_d"; the package ships "simbody-visualizer".
  setenv("SIMBODY_VISUALIZER_NAME", "simbody-visualizer", 0);
  for (const auto& s : states) {
    model::Plant plant(s.urdf, model::loadPlantParams(s.plant));
    const Replay rp = buildReplay(s, a.rate, false);
    model::VisualizerOptions vo;
    vo.title = "bruce view: " + a.dir + " (" + s.name + ")";
    vo.speed = a.speed;
    vo.loop = a.loop;
    vo.max_wall_seconds = a.seconds;
    vo.link_parents = rp.parents;
    std::cout << fmt::format(
                     "view: {} in Simbody's Visualizer ({} frames; menu Playback: play/pause, speed)\n",
                     s.name, rp.frames.size())
              << std::flush;
    model::replayInVisualizer(plant, rp.frames, vo);
  }
  return 0;
}

}  // namespace

Action addView(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand(
      "view", "Replay a run (states.csv / trial_*_states.csv) in Simbody's Visualizer, or write replay.html");
  sub->add_option("RUN_DIR", args->dir, "output folder of simulate, push, ...")->required();
  sub->add_flag("--html", args->html,
                "write RUN_DIR/replay.html (self-contained: open it from disk in a browser) instead");
  sub->add_option("--out,-o", args->out, "--html: write the page here instead");
  sub->add_option("--rate", args->rate, "frames per second replayed (the page, the Visualizer)")
      ->capture_default_str();
  sub->add_option("--trial", args->trial,
                  "only this one (the file name without _states.csv; 'run' for states.csv)");
  sub->add_option("--speed", args->speed, "Visualizer: playback speed (1 = real time)")
      ->check(positiveAtMost(1000))
      ->capture_default_str();
  sub->add_flag("--loop", args->loop, "Visualizer: start again at the end");
  sub->add_option("--seconds", args->seconds, "Visualizer: stop after this wall time [s] (0: at the end)")
      ->check(finiteIn(0, 86400))
      ->capture_default_str();
  sub->footer("Exit code: 0 ok, 2 bad input (no states file, unreadable URDF or plant file).");
  return [args] { return runView(*args); };
}

namespace {
const CommandRegistrar kRegister{"view", &addView};
}  // namespace

}  // namespace bruce::app
