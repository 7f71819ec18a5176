#include "states_file.hpp"

#include "output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace bruce::app {

namespace {
std::string absolute(const std::string& p) {
  std::error_code ec;
  const auto a = std::filesystem::weakly_canonical(std::filesystem::absolute(p), ec);
  return ec ? p : a.string();
}
void num(std::string& s, double v) {
  if (!std::isfinite(v)) {
    s += ',';
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%.9g", v);
  s += buf;
}
}  // namespace

StateLog::StateLog(const model::Plant& plant, const std::string& plant_file) {
  const model::PushParams& push = plant.push();
  char pbuf[128];
  std::snprintf(pbuf, sizeof pbuf, "%.9g %.9g %.9g", push.point.x(), push.point.y(), push.point.z());
  header_ = "# bruce-states 1\n# urdf: " + absolute(plant.urdfPath()) + "\n# plant: " + absolute(plant_file) +
            "\n# push: " + push.link + " " + pbuf + "\n";
  header_ += "t[s],base_x[m],base_y[m],base_z[m],base_qw,base_qx,base_qy,base_qz";
  for (const auto& n : plant.jointNames()) header_ += ",q_" + n + "[rad]";
  header_ +=
      ",com_x[m],com_y[m],com_z[m],zmp_x[m],zmp_y[m],fz_r_toe[N],fz_r_heel[N],fz_l_toe[N],fz_l_heel[N],"
      "push_fx[N],push_fy[N],push_fz[N]\n";
  text_ = header_;
}

void StateLog::clear() {
  text_ = header_;
  rows_ = 0;
}

void StateLog::add(const Observation& o, const Eigen::Vector3d& push_force_W) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", o.t);
  text_ += buf;
  for (int i = 0; i < 3; ++i) num(text_, o.base_pos_W[i]);
  num(text_, o.base_quat_W.w());
  num(text_, o.base_quat_W.x());
  num(text_, o.base_quat_W.y());
  num(text_, o.base_quat_W.z());
  for (Eigen::Index i = 0; i < o.joint_pos.size(); ++i) num(text_, o.joint_pos[i]);
  for (int i = 0; i < 3; ++i) num(text_, o.com_W[i]);
  num(text_, o.zmp_valid ? o.zmp_W.x() : std::nan(""));
  num(text_, o.zmp_valid ? o.zmp_W.y() : std::nan(""));
  for (const auto& f : o.contact_force_W) num(text_, f.z());
  for (int i = 0; i < 3; ++i) num(text_, push_force_W[i]);
  text_ += '\n';
  ++rows_;
}

void StateLog::write(const std::string& path) const { writeFileAtomic(path, text_); }

void writeStates(const std::string& path, const model::Plant& plant, const std::string& plant_file,
                 const std::vector<Observation>& obs, const std::vector<Eigen::Vector3d>& push_force) {
  StateLog log(plant, plant_file);
  for (std::size_t i = 0; i < obs.size(); ++i)
    log.add(obs[i], i < push_force.size() ? push_force[i] : Eigen::Vector3d::Zero());
  log.write(path);
}

}  // namespace bruce::app
