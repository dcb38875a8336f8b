#pragma once
// Fixed-size Eigen vectors from configuration lists (shared by the arm model, controller and sim).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/runtime/config.hpp"

namespace tp {

// A list of exactly N numbers at `key`, each within `range`; `fallback` when absent.
template <int N>
Eigen::Matrix<double, N, 1> GetVector(const ConfigNode& node, const std::string& key,
                                      const Eigen::Matrix<double, N, 1>& fallback, Range range = {}) {
  const std::vector<double> v =
      node.GetList(key, std::vector<double>(fallback.data(), fallback.data() + N), N, range);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
}

}  // namespace tp
