#pragma once
// The pieces of the problem loader that the arm loader shares (internal to io/).

#include <yaml-cpp/yaml.h>

#include <string>

#include "vsaopt/model/joint_params.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "yaml_reader.hpp"

namespace vsaopt::io::detail {

// Quantities both loaders read.
inline const Quantity kInertia{Dimension::plain, "kg m^2", Sign::positive};
inline const Quantity kLength{Dimension::plain, "m", Sign::positive};
inline const Quantity kTime{Dimension::time, "s", Sign::positive};

/// The file's YAML root after the raw-text checks (NUL bytes, nesting); InputError if it is no
/// YAML or empty (`expected_keys` named in the message).
YAML::Node parse_yaml(const std::string& text, const std::string& source,
                      const std::string& expected_keys);
/// One joint of an arm: the single joint's keys but link_inertia (the chain is the link) and
/// link.gravity_torque (robot.gravity acts on the chain).
model::JointParams read_arm_joint(MapReader j);
/// A command's bounds under `key`: a bound v or a pair [min, max] [rad/s].
model::Range read_command_bounds(MapReader& c, const std::string& key);
/// The `simulation:` map.
void read_simulation_options(MapReader s, sim::SimOptions& o, bool linear);

}  // namespace vsaopt::io::detail
