#pragma once
// Tangential contact models. A model declares what state it needs: the history-free model
// needs none, so a frictionless scene carries no springs, rotations or slip projection.

namespace loosepack {

// No tangential force: no contact springs, no rotational degrees of freedom.
struct NoTangential {
  static constexpr bool has_springs = false;
  static constexpr bool has_rotations = false;
};

}  // namespace loosepack
