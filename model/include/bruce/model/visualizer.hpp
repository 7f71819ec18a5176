#pragma once
// Replay of recorded frames in Simbody's Visualizer (a separate window process, `bruce view`):
// the plant is posed at each frame and drawn with Simbody's default body geometry, plus the
// skeleton (parent-child link segments), the CoM and its ground projection, the ZMP, the support
// polygon of the loaded contact points and the push arrow. Menu "Playback": play / pause,
// restart, speed x0.1-x4; slider "speed". Simbody types stay inside model/.
#include "bruce/common/observation.hpp"
#include "bruce/model/plant.hpp"

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace bruce::model {

/// What one replay frame shows. The pose (joint_pos, base) drives the Visualizer; the link
/// positions and the rest are drawn as they are.
struct ReplayFrame {
  double t = 0;                                          ///< [s]
  Eigen::VectorXd joint_pos;                             ///< link-side angles, URDF order [rad]
  Eigen::Vector3d base_pos_W = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d base_rpy = Eigen::Vector3d::Zero();    ///< body-fixed x-y-z [rad]
  std::vector<Eigen::Vector3d> link_pos_W;               ///< every link origin (Plant::linkPoses order)
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_W = Eigen::Vector2d::Zero();
  bool zmp_valid = false;
  std::array<Eigen::Vector3d, kNumContacts> contact_pos_W{};
  std::array<double, kNumContacts> contact_fz{};  ///< [N]
  Eigen::Vector3d push_point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_force_W = Eigen::Vector3d::Zero();  ///< [N], zero without a push
};

struct VisualizerOptions {
  std::string title = "bruce view";
  double speed = 1.0;             ///< playback speed (1 = real time)
  bool loop = false;              ///< start again at the end
  double max_wall_seconds = 0;    ///< stop after this wall time (0: at the end of the frames)
  std::vector<int> link_parents;  ///< parent of each link (index into link_pos_W, -1: none)
  double frame_rate = 30;         ///< frames drawn per second of wall time
};

/// Plays `frames` (time-ordered) on `plant`'s system. Returns when done (or the window closes).
/// Throws std::runtime_error when the Visualizer cannot start (no display, no executable).
void replayInVisualizer(Plant& plant, const std::vector<ReplayFrame>& frames,
                        const VisualizerOptions& options);

}  // namespace bruce::model
