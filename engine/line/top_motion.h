#pragma once
// Prescribed motion of a line's top node: the mean top point plus offsets from sinusoids and/or a time
// table (cubic Hermite interpolation with finite-difference slopes, so velocity is continuous), all
// multiplied by the start-up ramp when asked. Weak coupling later drives the top the same way from the
// hull motion.
#include <vector>

#include "engine/core/types.h"
#include "engine/io/scenario.h"

namespace fps::engine {

// Anything that prescribes a line's top: a user's motion (TopMotion) or the hull in weak coupling
// (coupling/fairlead_motion.h).
class TopMotionSource {
 public:
  virtual ~TopMotionSource() = default;
  // Position, velocity and acceleration of the top at time t.
  virtual void Evaluate(double t_s, Vec3* x, Vec3* v, Vec3* a) const = 0;
};

class TopMotion final : public TopMotionSource {
 public:
  TopMotion() = default;
  TopMotion(const TopMotionSpec& spec, const Vec3& mean_top, double ramp_s);

  // Position, velocity and acceleration of the top at time t.
  void Evaluate(double t_s, Vec3* x, Vec3* v, Vec3* a) const override;
  const Vec3& mean() const { return mean_; }

 private:
  void Offset(double t_s, Vec3* o, Vec3* ov, Vec3* oa) const;
  Vec3 mean_ = Vec3::Zero();
  std::vector<SinusoidSpec> sinusoids_;
  std::vector<double> t_;
  std::vector<Vec3> p_, slope_;
  bool ramp_ = true;
  double ramp_s_ = 0.0;
};

}  // namespace fps::engine
