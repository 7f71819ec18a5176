#include "bruce/model/visualizer.hpp"

#include "plant_impl.hpp"

#include <Simbody.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace bruce::model {

namespace {

SimTK::Vec3 v3(const Eigen::Vector3d& e) { return SimTK::Vec3(e.x(), e.y(), e.z()); }

// Colours shared with replay.html (apps/bruce/replay_html.cpp), so both read alike.
const SimTK::Vec3 kRobot(0.86, 0.24, 0.16), kCom(0.12, 0.35, 0.90), kZmp(0.08, 0.67, 0.24),
    kPush(1.0, 0.59, 0.0);

/// Convex hull (monotone chain) of 2-D points, counter-clockwise.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

class FrameDecorations : public SimTK::DecorationGenerator {
 public:
  FrameDecorations(const std::vector<int>& parents, double ground) : parents_(parents), ground_(ground) {}
  void setFrame(const ReplayFrame* f) { frame_ = f; }
  void generateDecorations(const SimTK::State&, SimTK::Array_<SimTK::DecorativeGeometry>& g) override {
    if (!frame_) return;
    const ReplayFrame& f = *frame_;
    for (std::size_t i = 0; i < f.link_pos_W.size() && i < parents_.size(); ++i) {
      const int p = parents_[i];
      if (p < 0) continue;
      g.push_back(SimTK::DecorativeLine(v3(f.link_pos_W[static_cast<std::size_t>(p)]), v3(f.link_pos_W[i]))
                      .setColor(kRobot)
                      .setLineThickness(6));
      g.push_back(SimTK::DecorativeSphere(0.012).setTransform(v3(f.link_pos_W[i])).setColor(kRobot));
    }
    g.push_back(SimTK::DecorativeSphere(0.02).setTransform(v3(f.com_W)).setColor(kCom));
    const Eigen::Vector3d com_ground(f.com_W.x(), f.com_W.y(), ground_);
    g.push_back(SimTK::DecorativeLine(v3(f.com_W), v3(com_ground)).setColor(kCom).setLineThickness(2));
    if (f.zmp_valid)
      g.push_back(SimTK::DecorativeSphere(0.012)
                      .setTransform(SimTK::Vec3(f.zmp_W.x(), f.zmp_W.y(), ground_))
                      .setColor(kZmp));
    std::vector<Eigen::Vector2d> loaded;
    for (int k = 0; k < kNumContacts; ++k)
      if (f.contact_fz[static_cast<std::size_t>(k)] > 0.5)
        loaded.push_back(f.contact_pos_W[static_cast<std::size_t>(k)].head<2>());
    const std::vector<Eigen::Vector2d> h = hull(loaded);
    for (std::size_t i = 0; i < h.size() && h.size() >= 2; ++i) {
      const Eigen::Vector2d& a = h[i];
      const Eigen::Vector2d& b = h[(i + 1) % h.size()];
      g.push_back(SimTK::DecorativeLine(SimTK::Vec3(a.x(), a.y(), ground_ + 1e-3),
                                        SimTK::Vec3(b.x(), b.y(), ground_ + 1e-3))
                      .setColor(kZmp)
                      .setLineThickness(3));
    }
    if (f.push_force_W.norm() > 0) {
      const Eigen::Vector3d tail = f.push_point_W - 0.008 * f.push_force_W;  // 25 N: a 0.2 m arrow
      g.push_back(
          SimTK::DecorativeArrow(v3(tail), v3(f.push_point_W), 0.04).setColor(kPush).setLineThickness(4));
    }
  }

 private:
  std::vector<int> parents_;
  double ground_;
  const ReplayFrame* frame_ = nullptr;
};

// Ids away from the Visualizer's own View menu (a menu id 1 crashes Debian's simbody-visualizer).
enum Menu { kPlayback = 7 };
enum Item { kPlayPause = 71, kRestart, kSlower, kFaster, kRealTime };
enum Slider { kSpeed = 7 };

}  // namespace

void replayInVisualizer(Plant& plant, const std::vector<ReplayFrame>& frames, const VisualizerOptions& o) {
  if (frames.empty()) return;
  Plant::Impl& P = plant.impl();
  SimTK::Visualizer viz(P.system);
  // Debian's simbody-visualizer (3.7) crashes (SIGSEGV; we then die of SIGPIPE on the next write)
  // when the first commands (window title, menus, slider, scene) reach it while it is still opening
  // its GLUT window: under Xvfb it failed 6 runs of 6 without this wait and passed 4 of 4 and the
  // pixel test 4 of 4 with it (tests/test_scenario_view.py visualizer). The protocol has no
  // "window ready" message to wait for, so the wait is a fixed one.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  viz.setShutdownWhenDestructed(true);
  viz.setWindowTitle(o.title);
  viz.setShowSimTime(true);
  viz.setBackgroundType(SimTK::Visualizer::GroundAndSky);
  viz.setGroundHeight(P.params.contact.ground_height);
  viz.setMode(SimTK::Visualizer::PassThrough);
  auto* deco = new FrameDecorations(o.link_parents, P.params.contact.ground_height);
  viz.addDecorationGenerator(deco);  // the Visualizer owns it
  SimTK::Array_<std::pair<SimTK::String, int>> items;
  items.push_back({"Play or pause", kPlayPause});
  items.push_back({"Restart", kRestart});
  items.push_back({"Slower", kSlower});
  items.push_back({"Faster", kFaster});
  items.push_back({"Real time", kRealTime});
  viz.addMenu("Playback", kPlayback, items);
  double speed = std::clamp(o.speed, 0.05, 4.0);
  viz.addSlider("speed", kSpeed, 0.05, 4.0, speed);
  auto* silo = new SimTK::Visualizer::InputSilo;
  viz.addInputListener(silo);  // owned by the Visualizer

  // z up (Simbody's default is y).
  viz.setSystemUpDirection(SimTK::ZAxis);
  bool camera_set = false;

  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  auto last = wall0;
  const double t0 = frames.front().t, t1 = frames.back().t;
  double t_play = t0;
  bool playing = true;
  std::size_t i = 0;
  const auto period = std::chrono::duration<double>(1.0 / std::max(1.0, o.frame_rate));
  for (;;) {
    int menu = 0, item = 0, slider = 0;
    SimTK::Real value = 0;
    while (silo->takeMenuPick(menu, item)) {
      if (item == kPlayPause) playing = !playing;
      if (item == kRestart) t_play = t0, i = 0;
      if (item == kSlower) speed = std::max(0.05, speed / 2);
      if (item == kFaster) speed = std::min(4.0, speed * 2);
      if (item == kRealTime) speed = 1.0;
    }
    while (silo->takeSliderMove(slider, value))
      if (slider == kSpeed) speed = value;
    const auto now = clock::now();
    if (playing) t_play += speed * std::chrono::duration<double>(now - last).count();
    last = now;
    if (t_play > t1) {
      if (!o.loop && o.max_wall_seconds <= 0) break;
      t_play = o.loop ? t0 : t1;
      i = o.loop ? 0 : i;
    }
    while (i + 1 < frames.size() && frames[i + 1].t <= t_play) ++i;
    if (t_play < frames[i].t) i = 0;
    const ReplayFrame& f = frames[i];
    plant.setPose(f.joint_pos, f.base_pos_W, f.base_rpy);
    P.state.setTime(f.t);
    P.system.realize(P.state, SimTK::Stage::Position);
    deco->setFrame(&f);
    viz.report(P.state);
    if (!camera_set) {  // once the first scene is there
      // 1.1 m away, in front and to the robot's left, 0.45 m up, looking at the middle of the
      // robot (the camera looks along its -z; pointCameraAt() is not reliable here).
      const Eigen::Vector3d c0 = frames.front().com_W;
      const SimTK::Vec3 eye(c0.x() + 0.9, c0.y() + 0.63, 0.45), target(c0.x(), c0.y(), 0.55 * c0.z());
      const SimTK::Vec3 z = (eye - target).normalize();
      const SimTK::Vec3 x = SimTK::cross(SimTK::Vec3(0, 0, 1), z).normalize();
      const SimTK::Vec3 y = SimTK::cross(z, x);
      const SimTK::Mat33 R(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
      viz.setCameraTransform(SimTK::Transform(SimTK::Rotation(R, true), eye));
      // Give the window, its menu and slider time to come up before scenes stream in:
      // Debian's simbody-visualizer was seen to crash when they arrive at once.
      std::this_thread::sleep_for(std::chrono::seconds(1));
      last = clock::now();
      camera_set = true;
    }
    if (o.max_wall_seconds > 0 && std::chrono::duration<double>(now - wall0).count() >= o.max_wall_seconds)
      break;
    std::this_thread::sleep_for(period);
  }
  deco->setFrame(nullptr);
}

}  // namespace bruce::model
