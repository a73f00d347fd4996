#include "engine/hull/wave_drift.h"

#include <cmath>
#include <sstream>

#include "engine/core/error.h"
#include "engine/hull/wamit_reference_point.h"
#include "engine/hull/wave_excitation.h"

namespace fps::engine {

WaveDrift::WaveDrift(const MeanDriftTable& table, std::span<const AiryComponent> components,
                     DriftMode mode, const Vec3& p_GO_body_m, double ref_x_m, double ref_y_m,
                     bool hold_mean)
    : mode_(mode), hold_mean_(hold_mean), p_GO_body_(p_GO_body_m) {
  std::vector<InputProblem> problems;
  terms_.reserve(components.size());
  for (std::size_t j = 0; j < components.size(); ++j) {
    const AiryComponent& c = components[j];
    const double beta = ComponentHeadingDeg(c);
    const auto d = LookupMeanDrift(table, c.omega_rad_s, beta);
    if (!d) {
      std::ostringstream path, msg;
      path << "waves[" << j << "].direction";
      msg << "heading " << beta << " deg is outside the mean-drift table's headings ["
          << table.heading_deg.front() << ", " << table.heading_deg.back()
          << "] deg, which do not span 360 deg";
      problems.push_back({path.str(), msg.str(), table.source, 0});
      continue;
    }
    const double a = c.amplitude_m;
    mean_ += a * a * *d;
    Term t;
    t.omega_rad_s = c.omega_rad_s;
    t.phase0_rad = c.kx_rad_m * ref_x_m + c.ky_rad_m * ref_y_m + c.phase_rad;
    t.g = a * d->cwiseAbs().cwiseSqrt();
    for (int i = 0; i < 6; ++i) t.sg(i) = (*d)(i) < 0.0 ? -t.g(i) : t.g(i);
    terms_.push_back(t);
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

// kNewman: F_i = 2 P_i Q_i, P_i = Σ_j a_j s_ij √|D_ij| cos θ_j, Q_i = Σ_j a_j √|D_ij| cos θ_j.
Vec6 WaveDrift::LoadAtReference(double t_s) const {
  if (mode_ == DriftMode::kMean) return mean_;
  Vec6 p = Vec6::Zero(), q = Vec6::Zero();
  for (const Term& term : terms_) {
    const double cos_theta = std::cos(term.phase0_rad - term.omega_rad_s * t_s);
    p.noalias() += cos_theta * term.sg;
    q.noalias() += cos_theta * term.g;
  }
  return 2.0 * p.cwiseProduct(q);
}

void WaveDrift::Prefetch(double t_s) {
  if (mode_ == DriftMode::kMean) return;
  cache_.Get(t_s, [this](double t) { return LoadAtReference(t); });
}

void WaveDrift::Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) {
  // Statics: the mean at full scale. Mean held: D̄ + s_w² (F(t) − D̄). Otherwise s_w² F(t).
  if (ctx.statics) {
    AddLoadAtReference(ReferenceOffset(s, p_GO_body_), mean_, out);
    return;
  }
  const double s2 = ctx.scale.waves * ctx.scale.waves;
  auto load = [this](double t) { return LoadAtReference(t); };
  if (hold_mean_) {
    const Vec6 f = mode_ == DriftMode::kMean ? mean_ : Vec6(mean_ + s2 * (cache_.Get(ctx.t_s, load) - mean_));
    AddLoadAtReference(ReferenceOffset(s, p_GO_body_), f, out);
    return;
  }
  if (s2 == 0.0) return;
  AddLoadAtReference(ReferenceOffset(s, p_GO_body_), s2 * cache_.Get(ctx.t_s, load), out);
}

}  // namespace fps::engine
