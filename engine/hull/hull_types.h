#pragma once
// What every hull load model and the rigid-body integrator share: the 12-component rigid-body state
// and the loads on the body. Conventions (DESIGN.md §2 Hull): global frame z up, z = 0 at the mean
// free surface; body frame at the CG; Euler angles θ = (roll γ, pitch α, yaw β), see core/rotations.h.
#include "engine/core/types.h"
#include "engine/environment/fluid_field.h"

namespace fps::engine {

struct RigidBodyState {
  Vec3 position = Vec3::Zero();  // x_G, CG in the global frame [m]
  Vec3 euler = Vec3::Zero();     // θ = (γ, α, β) [rad]
  Vec3 velocity = Vec3::Zero();  // v = dx_G/dt, global frame [m/s]
  Vec3 omega = Vec3::Zero();     // ω, angular velocity in BODY components [rad/s]
};

// Loads on the body. force and moment are global components, the moment about the CG. Loads
// proportional to the body's acceleration are not in force/moment but in added_mass (global
// components, about the CG, acting on [a_G; ω̇_global]): the total load is
//   [force; moment] - added_mass [a_G; ω̇_global],
// which the rigid-body equations move to their left-hand side (paper eq. 10).
struct HullLoads {
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  Mat6 added_mass = Mat6::Zero();

  void Clear() {
    force.setZero();
    moment.setZero();
    added_mass.setZero();
  }
};

// Time and ramp factors at which loads are evaluated. FieldScale multiplies waves and current as for
// the lines; wind multiplies the wind loads. Hydrostatics and gravity are never ramped.
// statics: set by the coupled statics (equilibrium under weight, buoyancy, current, MEAN wind and
// MEAN drift, DESIGN.md §2): models whose load has a steady part add that time mean whatever the
// ramp factors say (WaveDrift: Σ a² D at full wave scale; WindLoad: the mean wind, no gust).
struct LoadContext {
  double t_s = 0.0;
  FieldScale scale;
  double wind = 1.0;
  bool statics = false;
};

// A contributor to the hull's loads (Morison members, hydrostatics, radiation, excitation, drift,
// wind...). Add() ADDS its loads into out (never clears it) and may be called many times per step
// (RK4 stages, Newton iterations) at trial states; AcceptStep() is called once per accepted hull step
// with the accepted state, for models with memory (radiation convolution). Implementations allocate
// nothing in Add/AcceptStep (work arrays are sized at construction). Not thread-safe per instance.
class HullLoadModel {
 public:
  virtual ~HullLoadModel() = default;
  virtual void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) = 0;
  virtual void AcceptStep(const RigidBodyState& /*s*/, double /*t_s*/) {}
  // Computes ahead whatever part of the loads depends on time alone, for a later Add at exactly
  // t_s (WaveExcitation, WaveDrift: their LoadCache). Weak coupling calls it for the next step's
  // stage times inside the line phase, on another task than AcceptStep, so an override may touch
  // only data that neither its own AcceptStep nor any other model touches. It must not change what
  // a later Add returns (the same bits with or without it).
  virtual void Prefetch(double /*t_s*/) {}
  // AcceptStep in parts, for a caller that runs them concurrently (the pipelined weak coupling's
  // hull task, docs/performance.md §33): BeginAccept(s, t_s), then AcceptPart(k) for every k in
  // [0, AcceptParts()) in any order or at once (each part writes only its own data), then
  // EndAccept(). Together exactly AcceptStep(s, t_s), the same bits. Default: all in BeginAccept.
  virtual void BeginAccept(const RigidBodyState& s, double t_s) { AcceptStep(s, t_s); }
  virtual int AcceptParts() const { return 0; }
  virtual void AcceptPart(int /*k*/) {}
  virtual void EndAccept() {}
};

}  // namespace fps::engine
