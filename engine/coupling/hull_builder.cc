#include "engine/coupling/hull_builder.h"

#include <algorithm>

#include "engine/core/error.h"
#include "engine/core/rotations.h"
#include "engine/hull/constant_coefficients.h"
#include "engine/hull/linear_hydrostatics.h"
#include "engine/hull/wave_excitation.h"
#include "engine/hull/wind_load.h"

namespace fps::engine {

RigidBodyProperties HullRigidBody(const HullSpec& h) {
  RigidBodyProperties props;
  props.mass_kg = h.mass_kg;
  props.inertia_body_kg_m2 = h.mass_kg * h.radii_of_gyration_m.cwiseAbs2().asDiagonal().toDenseMatrix();
  return props;
}

RigidBodyState InitialHullState(const HullSpec& h) {
  RigidBodyState s;
  s.position = h.cg_m + h.initial_offset_m;
  s.euler = h.euler_deg * kDegToRad;
  return s;
}

Vec3 BodyPointFromInputPose(const HullSpec& h, const Vec3& x_m) {
  return GlobalToBody(h.euler_deg * kDegToRad) * (x_m - h.cg_m);
}

std::vector<HullMemberSpec> HullMembersInBody(const HullSpec& h) {
  std::vector<HullMemberSpec> out;
  for (const HullMemberInput& m : h.members) {
    HullMemberSpec s;
    s.name = m.name;
    s.end_a_body_m = BodyPointFromInputPose(h, m.end_a_m);
    s.end_b_body_m = BodyPointFromInputPose(h, m.end_b_m);
    s.diameter_m = m.diameter_m;
    s.Cd_normal = m.Cd_normal;
    s.Ca_normal = m.Ca_normal;
    s.Cd_axial = m.Cd_axial;
    s.Ca_axial = m.Ca_axial;
    s.cap_a = m.cap_a;
    s.cap_b = m.cap_b;
    s.strips = m.strips;
    s.buoyancy = m.buoyancy;
    out.push_back(s);
  }
  return out;
}

PrescribedHullMotionSpec HullPrescribedMotion(const HullSpec& h, double ramp_s) {
  const PrescribedMotionInput& pm = h.prescribed_motion;
  PrescribedHullMotionSpec spec;
  spec.mean_position_m = pm.mean_position_m;
  spec.mean_euler_rad = pm.mean_euler_deg * kDegToRad;
  for (const HullSinusoidInput& s : pm.sinusoids) {
    HullSinusoid k;
    k.dof = static_cast<HullDof>(s.dof);
    k.amplitude = s.dof >= 3 ? s.amplitude * kDegToRad : s.amplitude;
    k.period_s = s.period_s;
    k.phase_rad = s.phase_deg * kDegToRad;
    spec.sinusoids.push_back(k);
  }
  spec.table_t_s = pm.table_t_s;
  for (const Vec6& o : pm.table_offsets) {
    Vec6 si = o;
    si.tail<3>() *= kDegToRad;
    spec.table_offsets.push_back(si);
  }
  spec.ramp_s = pm.ramp ? ramp_s : 0.0;
  return spec;
}

MorisonParts HullMemberParts(const HullSpec& h) {
  const PotentialFlowSpec& pf = h.potential_flow;
  const bool potential_first_order =
      pf.present && (pf.radiation != RadiationModel::kNone || !pf.excitation_file.empty());
  const bool buoyancy = ResolvedHydrostaticsModel(h) == HydrostaticsModel::kMembers;
  if (potential_first_order) return buoyancy ? MorisonParts::kBuoyancyAndDrag : MorisonParts::kDrag;
  return buoyancy ? MorisonParts::kAll : MorisonParts::kHydrodynamic;
}

// A(ω) = A_i + s (A_{i+1} − A_i), s = (ω − ω_i)/(ω_{i+1} − ω_i); B likewise.
void RadiationCoefficientsAt(const RadiationTable& t, double w, Mat6* A, Mat6* B) {
  const auto& om = t.omega_rad_s;
  FPS_DEMAND(!om.empty() && w >= om.front() && w <= om.back(),
             "omega " << w << " outside the radiation table " << t.source);
  if (om.size() == 1) {
    *A = t.added_mass.front();
    *B = t.damping.front();
    return;
  }
  const std::size_t i =
      std::min<std::size_t>(std::upper_bound(om.begin(), om.end(), w) - om.begin(), om.size() - 1) - 1;
  const double s = (w - om[i]) / (om[i + 1] - om[i]);
  *A = t.added_mass[i] + s * (t.added_mass[i + 1] - t.added_mass[i]);
  *B = t.damping[i] + s * (t.damping[i + 1] - t.damping[i]);
}

HullBuild BuildHull(const Scenario& sc, const Ocean& ocean) {
  const HullSpec& h = sc.hull;
  const EnvironmentSpec& env = sc.environment;
  const PotentialFlowSpec& pf = h.potential_flow;
  HullBuild b;
  b.wind = std::make_unique<Wind>(env.wind);
  b.model = std::make_unique<HullModel>(HullRigidBody(h));
  HullModel& model = *b.model;
  auto add = [&](const char* name, std::unique_ptr<HullLoadModel> m) {
    b.model_names.push_back(name);
    model.AddModel(std::move(m));
  };
  b.wamit_origin_body_m = pf.origin_m - h.cg_m;  // rest pose: body axes = global axes
  const Vec3& X_O = b.wamit_origin_body_m;

  // 1. Gravity.
  add("gravity", std::make_unique<GravityLoad>(h.mass_kg, env.gravity_m_s2));

  // 2. Hydrostatics.
  const HydrostaticsModel hydro = ResolvedHydrostaticsModel(h);
  auto make_members = [&]() {
    auto m = std::make_unique<MorisonHull>(HullMembersInBody(h), env.water_density_kg_m3, env.gravity_m_s2, &ocean,
                                           HullMemberParts(h));
    // The members' wave kinematics on the lines' time grid (environment.waves.kinematics_interval_s),
    // ramped as the couplings ramp the waves (analysis.ramp_s).
    if (env.kinematics_interval_s > 0.0) m->EnableTimeGrid(env.kinematics_interval_s, sc.analysis.ramp_s);
    b.members = m.get();
    return m;
  };
  if (hydro == HydrostaticsModel::kLinear) {
    // Centred on the REST pose (upright, CG at cg_m): a run may start heeled or offset for a decay
    // test, and the restoring must still pull it back there.
    const LinearHydrostaticsSpec& hs = h.hydrostatics;
    LinearHydrostaticsParams p;
    p.reference_point_body_m = hs.reference_point_m - h.cg_m;
    p.reference_position_m = hs.reference_point_m;
    p.reference_euler_rad = Vec3::Zero();
    p.stiffness = hs.stiffness;
    p.buoyancy_N = env.water_density_kg_m3 * env.gravity_m_s2 * hs.displaced_volume_m3;
    p.buoyancy_centre_body_m = hs.buoyancy_centre_m - h.cg_m;
    add("linear_hydrostatics", std::make_unique<LinearHydrostatics>(p));
  } else if (hydro == HydrostaticsModel::kMembers) {
    add("members", make_members());
  }

  // 3. Morison members (their hydrodynamic part), unless already in 2.
  if (!h.members.empty() && hydro != HydrostaticsModel::kMembers) add("members", make_members());

  // 4. Potential flow.
  if (pf.present) {
    const std::span<const AiryComponent> comps = ocean.waves().components();
    if (pf.radiation == RadiationModel::kMemory) {
      FPS_DEMAND(pf.radiation_table && pf.radiation_table->has_infinite_frequency, "radiation memory needs A(inf)");
      RetardationKernel kernel = ComputeRetardationKernel(*pf.radiation_table, sc.analysis.dt_s, pf.truncation_s);
      auto m = std::make_unique<RadiationMemory>(std::move(kernel), pf.radiation_table->added_mass_infinite, X_O, 0.0);
      b.radiation_memory = m.get();
      add("radiation_memory", std::move(m));
    } else if (pf.radiation == RadiationModel::kConstant) {
      FPS_DEMAND(pf.radiation_table != nullptr, "constant radiation needs its table");
      Mat6 A, B;
      RadiationCoefficientsAt(*pf.radiation_table, pf.frequency_rad_s, &A, &B);
      add("radiation_constant", std::make_unique<LinearRadiation>(A, B, X_O));
    }
    if (pf.excitation_table)
      add("wave_excitation",
          std::make_unique<WaveExcitation>(*pf.excitation_table, comps, X_O, pf.origin_m.x(), pf.origin_m.y()));
    if (pf.drift != DriftModel::kNone) {
      FPS_DEMAND(pf.drift_table != nullptr, "drift needs its table");
      auto m = std::make_unique<WaveDrift>(*pf.drift_table, comps,
                                           pf.drift == DriftModel::kNewman ? DriftMode::kNewman : DriftMode::kMean,
                                           X_O, pf.origin_m.x(), pf.origin_m.y(),
                                           /*hold_mean=*/sc.analysis.start == StartMode::kStatics);
      b.drift = m.get();
      add("wave_drift", std::move(m));
    }
  }

  // 5. Wind.
  if (h.wind.present) {
    WindLoadParams p;
    p.frontal_area_m2 = h.wind.frontal_area_m2;
    p.lateral_area_m2 = h.wind.lateral_area_m2;
    p.reference_length_m = h.wind.reference_length_m;
    p.centre_of_pressure_B = BodyPointFromInputPose(h, h.wind.centre_of_pressure_m);
    p.relative_velocity = h.wind.relative_velocity;
    for (const HullWindRow& r : h.wind.coefficients) p.coefficients.push_back({r.angle_deg, r.cx, r.cy, r.cmz});
    add("wind", std::make_unique<WindLoad>(*b.wind, env.wind.air_density_kg_m3, std::move(p)));
  }

  // 6. Constant coefficients.
  if (!h.added_mass.isZero() || !h.damping.isZero())
    add("constant_coefficients", std::make_unique<ConstantHullCoefficients>(h.added_mass, h.damping));
  return b;
}

}  // namespace fps::engine
