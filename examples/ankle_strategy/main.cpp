// An ankle strategy on top of bruce's posture PD, run on the simulated BRUCE through one push.
// Prints the peak CoM excursion with and without the ankle term; exits 0 when both stood.
#include <bruce/control/joint_pd.hpp>
#include <bruce/model/plant_params.hpp>
#include <bruce/model/simulation.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

class AnkleStrategy final : public bruce::Controller {
 public:
  AnkleStrategy(std::vector<int> ankles, double k) : ankles_(std::move(ankles)), k_(k) {}
  void reset(const bruce::Observation& o) override {
    pd_.reset(o);
    x0_ = 0;
    for (const auto& p : o.contact_pos_W) x0_ += p.x() / bruce::kNumContacts;
  }
  void compute(const bruce::Observation& o, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    pd_.compute(o, tau);  // hold the posture; then lean the shanks against the CoM's drift
    const double dcm_x = o.com_W.x() + 0.19 * o.com_vel_W.x() - x0_;  // b = sqrt(0.365 / g)
    for (int a : ankles_) tau[a] -= k_ * dcm_x;  // ankle axes are -y: this pushes the CoM back
  }
  const char* name() const noexcept override { return "ankle"; }

 private:
  bruce::control::JointPd pd_;
  std::vector<int> ankles_;
  double k_, x0_ = 0;
};

double peakExcursion(const std::string& data, double k, bool& stood) {
  bruce::model::Plant plant(data + "/bruce/bruce.urdf",
                            bruce::model::loadPlantParams(data + "/bruce/plant.yaml"));
  std::vector<int> ankles;
  for (int a = 0; a < plant.numActuators(); ++a)
    if (plant.actuatorNames()[a].rfind("ankle", 0) == 0) ankles.push_back(a);
  const Eigen::VectorXd q = plant.stancePose(0.365);
  plant.setPose(q, Eigen::Vector3d(0, 0, plant.standingBaseHeight(q, Eigen::Vector3d::Zero())),
                Eigen::Vector3d::Zero());
  bruce::model::PushParams push;  // 25 N for 8 ms at the torso (0.2 N s), 0.5 s after settling
  push.enabled = true;
  push.start = 1.5;
  plant.setPush(push);
  AnkleStrategy ctrl(ankles, k);
  bruce::model::Simulation sim(plant, {});  // CVODE, rtol 1e-4, 1 kHz
  sim.setController(&ctrl);
  sim.settle(1.0, 2.0);
  const Eigen::Vector3d c0 = sim.observation().com_W;
  double peak = 0;
  sim.runUntil(push.start + 3.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    peak = std::max(peak, std::abs(o.com_W.x() - c0.x()));
  });
  stood = sim.observation().com_W.z() > c0.z() - 0.02;
  return peak;
}

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : BRUCE_DATA;
  bool pd_stood = false, ankle_stood = false;
  const double pd = peakExcursion(data, 0.0, pd_stood), ankle = peakExcursion(data, 40.0, ankle_stood);
  std::printf("peak CoM x excursion: posture PD %.2f mm, with the ankle strategy %.2f mm\n", pd * 1e3,
              ankle * 1e3);
  return pd_stood && ankle_stood ? 0 : 1;
}
