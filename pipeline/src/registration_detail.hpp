#pragma once
// Shared by the registration translation units.
#include <vector>

#include "pipeline/point_index.hpp"
#include "pipeline/registration.hpp"

namespace skinlaser {

/// Fitness and rmse of T as Open3D computes them (the nearest target point within `distance`).
RegistrationResult evaluateRegistration(const std::vector<Eigen::Vector3d>& source, const PointIndex& target,
                                        const Pose& T, double distance);

}  // namespace skinlaser
