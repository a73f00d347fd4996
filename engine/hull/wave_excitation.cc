#include "engine/hull/wave_excitation.h"

#include <cmath>
#include <sstream>

#include "engine/core/error.h"
#include "engine/hull/wamit_reference_point.h"

namespace fps::engine {

double ComponentHeadingDeg(const AiryComponent& c) {
  return std::atan2(c.sin_dir, c.cos_dir) / kDegToRad;
}

WaveExcitation::WaveExcitation(const ExcitationTable& table,
                               std::span<const AiryComponent> components, const Vec3& p_GO_body_m,
                               double ref_x_m, double ref_y_m)
    : p_GO_body_(p_GO_body_m) {
  std::vector<InputProblem> problems;
  terms_.reserve(components.size());
  for (std::size_t j = 0; j < components.size(); ++j) {
    const AiryComponent& c = components[j];
    const double beta = ComponentHeadingDeg(c);
    const auto x = LookupExcitation(table, c.omega_rad_s, beta);
    if (!x) {
      std::ostringstream path, msg;
      path << "waves[" << j << "].direction";
      msg << "heading " << beta << " deg is outside the excitation table's headings ["
          << table.heading_deg.front() << ", " << table.heading_deg.back()
          << "] deg, which do not span 360 deg";
      problems.push_back({path.str(), msg.str(), table.source, 0});
      continue;
    }
    if (x->cwiseAbs().maxCoeff() == 0.0) continue;  // above the table's frequencies, or a zero row
    // A_j = a_j e^{-i(k_j·x_r + φ_j)}, C_j = A_j X_j.
    const double arg = c.kx_rad_m * ref_x_m + c.ky_rad_m * ref_y_m + c.phase_rad;
    const std::complex<double> amp = c.amplitude_m * std::polar(1.0, -arg);
    const CVec6 cj = amp * *x;
    terms_.push_back({c.omega_rad_s, cj.real(), cj.imag()});
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

// F = Σ_j (Re C_j cos ω_j t - Im C_j sin ω_j t).
Vec6 WaveExcitation::LoadAtReference(double t_s) const {
  Vec6 f = Vec6::Zero();
  for (const Term& term : terms_) {
    const double wt = term.omega_rad_s * t_s;
    f.noalias() += std::cos(wt) * term.re - std::sin(wt) * term.im;
  }
  return f;
}

void WaveExcitation::Prefetch(double t_s) {
  cache_.Get(t_s, [this](double t) { return LoadAtReference(t); });
}

void WaveExcitation::Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) {
  if (ctx.scale.waves == 0.0) return;
  const Vec6& f = cache_.Get(ctx.t_s, [this](double t) { return LoadAtReference(t); });
  AddLoadAtReference(ReferenceOffset(s, p_GO_body_), ctx.scale.waves * f, out);
}

}  // namespace fps::engine
