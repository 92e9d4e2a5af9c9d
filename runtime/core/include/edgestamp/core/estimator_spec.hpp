// An estimator as the user names it: its own name, a strategy of the plugin, parameters.
#pragma once

#include <string>
#include <vector>

#include "edgestamp/core/plugin_loader.hpp"

namespace edgestamp {

struct EstimatorSpec {
  std::string name;
  std::string strategy;
  std::vector<Parameter> parameters;
};

// Parses the command-line form NAME=STRATEGY[:KEY=VALUE[,KEY=VALUE...]], e.g.
// "ts3=time_stamping:events=5,order=2,skip=3". Throws Error quoting the text on bad syntax.
EstimatorSpec parse_estimator_spec(const std::string& text);

}  // namespace edgestamp
