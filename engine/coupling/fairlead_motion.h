#pragma once
// A line's top driven by the hull in weak coupling: within one hull step [t0, t1] the fairlead
// follows the cubic Hermite curve through its positions and velocities at both ends (taken from the
// hull states at t0 and t1), so line substeps see a C1 top motion, exact for motions cubic in time.
// Acceleration is the Hermite curve's second derivative.
#include <algorithm>

#include "engine/coupling/hull_kinematics.h"
#include "engine/line/top_motion.h"

namespace fps::engine {

class FairleadMotion final : public TopMotionSource {
 public:
  // The fairlead at rest at p (statics, start).
  void Hold(const Vec3& x) {
    t0_ = 0.0;
    h_ = 0.0;
    x0_ = x1_ = x;
    v0_ = v1_ = Vec3::Zero();
  }
  void SetSegment(double t0, const PointMotion& p0, double t1, const PointMotion& p1) {
    t0_ = t0;
    h_ = t1 - t0;
    x0_ = p0.x;
    v0_ = p0.v;
    x1_ = p1.x;
    v1_ = p1.v;
  }
  // Hermite basis h00 = 2s³−3s²+1, h10 = s³−2s²+s, h01 = −2s³+3s², h11 = s³−s², s = (t−t0)/h;
  // x = h00 x0 + h10 h v0 + h01 x1 + h11 h v1. Times outside [t0, t1] are clamped to the segment.
  void Evaluate(double t_s, Vec3* x, Vec3* v, Vec3* a) const override {
    if (h_ <= 0.0) {
      *x = x0_;
      v->setZero();
      a->setZero();
      return;
    }
    const double s = std::clamp((t_s - t0_) / h_, 0.0, 1.0);
    const double s2 = s * s, s3 = s2 * s;
    *x = (2 * s3 - 3 * s2 + 1) * x0_ + (s3 - 2 * s2 + s) * h_ * v0_ + (-2 * s3 + 3 * s2) * x1_ +
         (s3 - s2) * h_ * v1_;
    *v = ((6 * s2 - 6 * s) * x0_ + (-6 * s2 + 6 * s) * x1_) / h_ + (3 * s2 - 4 * s + 1) * v0_ +
         (3 * s2 - 2 * s) * v1_;
    *a = ((12 * s - 6) * x0_ + (-12 * s + 6) * x1_) / (h_ * h_) + ((6 * s - 4) * v0_ + (6 * s - 2) * v1_) / h_;
  }

 private:
  double t0_ = 0.0, h_ = 0.0;
  Vec3 x0_ = Vec3::Zero(), v0_ = Vec3::Zero(), x1_ = Vec3::Zero(), v1_ = Vec3::Zero();
};

}  // namespace fps::engine
