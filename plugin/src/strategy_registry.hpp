// The strategies this plugin offers, by name, with their parameter checks.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>

#include "edgestamp/estimator.hpp"
#include "parameters.hpp"

namespace edgestamp {

// Each strategy's `parameters` listing is generated from its table (strategy_parameters).
std::span<const edgestamp_strategy_info> strategy_infos();

// A strategy's parameter table, which its listing shows and create checks; empty for a
// strategy without parameters or an unknown name.
std::span<const ParameterSpec> strategy_parameters(std::string_view name);

// A configured estimator, or nullptr for an unknown strategy name. Throws ParameterError
// naming the key and its allowed range for an invalid parameter or axis.
std::unique_ptr<Estimator> create_strategy(std::string_view name, const Axis& axis,
                                           const edgestamp_param* params, std::size_t count);

}  // namespace edgestamp
