#include "identify_figure.hpp"

#include "bruce/common/atomic_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace bruce::app {

Figure validationFigure(const identification::JointResult& jr) {
  Figure fig;
  fig.title = fmt::format("{}: held-out validation ({} friction; NRMSE deflection {:.4f}, rate {:.4f})",
                          jr.joint, jr.friction_law, jr.nrmse_deflection, jr.nrmse_rate);
  fig.x_label = "time [s]";
  Panel defl{"spring deflection theta - q", "[rad]", {}};
  Panel rate{"motor rate theta_dot", "[rad/s]", {}};
  Series dm{"measured", {}, {}}, dp{"model free run", {}, {}, true};
  Series wm{"measured", {}, {}}, wp{"model free run", {}, {}, true};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const identification::JointResult::Trace& t : jr.validation) {
    if (t.t.empty()) continue;
    if (!dm.x.empty())
      for (Series* s : {&dm, &dp, &wm, &wp}) s->x.push_back(t.t.front()), s->y.push_back(nan);
    dm.x.insert(dm.x.end(), t.t.begin(), t.t.end());
    dm.y.insert(dm.y.end(), t.deflection_measured.begin(), t.deflection_measured.end());
    dp.x.insert(dp.x.end(), t.t.begin(), t.t.end());
    dp.y.insert(dp.y.end(), t.deflection_model.begin(), t.deflection_model.end());
    wm.x.insert(wm.x.end(), t.t.begin(), t.t.end());
    wm.y.insert(wm.y.end(), t.rate_measured.begin(), t.rate_measured.end());
    wp.x.insert(wp.x.end(), t.t.begin(), t.t.end());
    wp.y.insert(wp.y.end(), t.rate_model.begin(), t.rate_model.end());
  }
  defl.series = {dm, dp};
  rate.series = {wm, wp};
  fig.panels = {defl, rate};
  return fig;
}

std::vector<std::string> writeValidationFigures(const std::string& out,
                                                const identification::IdentifyResult& r) {
  std::vector<std::string> files;
  for (const identification::JointResult& jr : r.joints) {
    bool any = false;
    for (const auto& t : jr.validation) any = any || !t.t.empty();
    if (!jr.fitted || !any) continue;
    const std::string name = "validation_" + jr.joint + ".svg";
    writeFileAtomic(out + "/" + name, renderSvg(validationFigure(jr)));
    files.push_back(name);
  }
  return files;
}

}  // namespace bruce::app
