#pragma once
// The validation figure of `bruce identify` (docs/identification.md): per fitted joint, the
// measured spring deflection theta - q and motor rate against the identified model's free run
// over the held-out end of each log, written as validation_<joint>.svg into the output folder
// (report.html, where the run folder has one, shows every SVG of the folder).
#include "bruce/identification/identify.hpp"
#include "svg_plot.hpp"

#include <string>

namespace bruce::app {

/// The figure of one joint (two panels: deflection, rate); logs follow each other, NaN between.
Figure validationFigure(const identification::JointResult& joint);

/// Write validation_<joint>.svg for every fitted joint with held-out samples; returns the file names.
std::vector<std::string> writeValidationFigures(const std::string& out,
                                                const identification::IdentifyResult& r);

}  // namespace bruce::app
