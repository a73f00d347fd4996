#pragma once
// Constant added mass and linear damping about the CG (global axes): the simplest hydrodynamic
// model of a hull, for verification cases and for users who have only frequency-domain coefficients
// at one frequency. Loads: added_mass += A; [F; M] −= B [v_G; ω_g]. Never ramped.
#include "engine/core/rotations.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

class ConstantHullCoefficients final : public HullLoadModel {
 public:
  ConstantHullCoefficients(const Mat6& added_mass, const Mat6& damping) : A_(added_mass), B_(damping) {}
  void Add(const RigidBodyState& s, const LoadContext& /*ctx*/, HullLoads& out) override {
    Vec6 v;
    v.head<3>() = s.velocity;
    v.tail<3>() = GlobalToBodyTransposed(s) * s.omega;
    const Vec6 f = B_ * v;
    out.force -= f.head<3>();
    out.moment -= f.tail<3>();
    out.added_mass += A_;
  }

 private:
  static Mat3 GlobalToBodyTransposed(const RigidBodyState& s) { return GlobalToBody(s.euler).transpose(); }
  Mat6 A_, B_;
};

}  // namespace fps::engine
