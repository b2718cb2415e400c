// The paper's experiments as specs (DESIGN.md §6; paper §5.2-5.7): one per figure or table,
//   fig3 fig4 fig5-6 fig7 fig8 fig9-10 fig11-12 fig13 fig14 fig15-17 fig18 table2,
// each with its full size (the paper's: five seeds unless it says otherwise, its episode
// counts) and a quick size for CI.
#pragma once

#include <string>
#include <vector>

#include "sert/experiments/spec.h"

namespace sert::experiments {

const std::vector<ExperimentSpec>& PaperSpecs();
// The spec named `name`; InputError listing the known names otherwise.
const ExperimentSpec& FindSpec(const std::string& name);

}  // namespace sert::experiments
