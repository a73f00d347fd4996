#pragma once
// Linear hydrostatic restoring and gravity as hull load models.
//
// WHO CARRIES THE WEIGHT. Gravity is NOT part of LinearHydrostatics and NOT part of the rigid body:
// it is its own model, GravityLoad (−m g ẑ at the CG, hence no moment about the CG). A freely
// floating hull is therefore {GravityLoad, LinearHydrostatics}; it is in equilibrium at q = q0 when
// ρ g V = m g and the centre of buoyancy is vertically above (or below) the CG at q0.
//
// LINEAR HYDROSTATICS about a reference point O, fixed in the body at body coordinates X_O (from the
// CG), r_O = Aᵀ X_O its global offset from the CG, x_O = x_G + r_O its global position:
//   q − q0 = ( x_O − x_O0 ,  θ − θ0 )                        (6 DOFs of O; Euler angles as rotations)
//   [F; M_O] = −C (q − q0) + [ ρgV ẑ ;  c0 × ρgV ẑ ]        (force; moment about O)
//   M_G = M_O + r_O × F                                     (moment about the CG, exact transfer)
// where C is the 6×6 hydrostatic (buoyancy and water-plane) stiffness about O, and c0 = A(θ0)ᵀ (X_B − X_O)
// is the arm from O to the centre of buoyancy B at q0, held FIXED: how the buoyancy's line of action
// moves with the rotation is already in C (e.g. C44 ∋ ρ g V z_B, C46 = −ρ g V x_B), so letting the arm
// rotate too would count it twice. For q0 = 0 the Euler-angle increments are small rotations about the
// global axes; with a non-zero θ0 they are increments of Euler angles and C must be given for them.
//
// THE MASS'S CONTRIBUTION. A WAMIT .hst matrix is buoyancy-only (WAMIT run with VCG = 0); the total
// stiffness about O of a free-floating body has in addition (z_G, x_G, y_G: the CG relative to O)
//   C44 −= m g z_G,  C55 −= m g z_G,  C46 += m g x_G,  C56 += m g y_G.
// Here those terms need not be (and must not be) added to C: they are the linearisation of the weight's
// moment about O, and in this engine the weight acts at the CG and moments are taken about the CG. The
// exact transfer M_G = M_O + r_O × F with the ROTATING arm r_O = Aᵀ X_O produces them: e.g. for a pitch
// φ about the CG with O above it (X_O = (0, 0, −z_G), F ≈ ρgV ẑ = m g ẑ), r_O ≈ X_O + φ ŷ × X_O gives
// (r_O × F)_y = z_G m g φ, i.e. an effective C55 = C55_hst − m g z_G about the CG. The test
// linear_hydrostatics_test checks the whole linearisation against the total WAMIT matrix.
//
// Units: N, m, rad; C in N/m, N/rad, N m/m, N m/rad. Never ramped. No allocation in Add.
#include "engine/core/types.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

struct LinearHydrostaticsParams {
  Vec3 reference_point_body_m = Vec3::Zero();  // X_O, body coordinates relative to the CG
  Vec3 reference_position_m = Vec3::Zero();    // x_O0, global position of O at q0
  Vec3 reference_euler_rad = Vec3::Zero();     // θ0
  Mat6 stiffness = Mat6::Zero();               // C about O (see above), rows (F; M_O), columns q
  double buoyancy_N = 0.0;                     // ρ g V, constant, upward
  Vec3 buoyancy_centre_body_m = Vec3::Zero();  // X_B at q0, body coordinates relative to the CG
};

// A WAMIT-style description: the buoyancy-only hydrostatic matrix about the WAMIT origin O with the
// body at rest with body axes parallel to the global axes (θ0 = 0).
struct WamitHydrostatics {
  Mat6 c_hst = Mat6::Zero();            // dimensional C about O (see DimensionalWamitHydrostatics)
  Vec3 origin_body_m = Vec3::Zero();    // X_O: the WAMIT origin in body coordinates (from the CG)
  Vec3 origin_position_m = Vec3::Zero();  // x_O0: the WAMIT origin at rest, global (usually z = 0)
  double displaced_volume_m3 = 0.0;     // V at rest
  Vec3 buoyancy_centre_m = Vec3::Zero();  // centre of buoyancy relative to O (WAMIT XB, YB, ZB)
  double water_density_kg_m3 = 1025.0;
  double gravity_m_s2 = 9.80665;
};

// WAMIT's nondimensional .hst entries to dimensional ones (the WAMIT convention, as restated in the
// shared data/oc4-semi/README.md):
//   C_ij = ρ g L^k C̄_ij,  k = 2 + (number of rotational indices among i, j)
// (k = 2 for (3,3), 3 for (3,4), (3,5), ..., 4 for (4,4), (4,6), (5,5), ...). L = ULEN [m].
Mat6 DimensionalWamitHydrostatics(const Mat6& c_bar, double rho_kg_m3, double g_m_s2, double ulen_m);

class LinearHydrostatics final : public HullLoadModel {
 public:
  explicit LinearHydrostatics(const LinearHydrostaticsParams& p);
  // From WAMIT data: X_B = X_O + buoyancy_centre, ρgV from the volume, θ0 = 0, C = c_hst.
  explicit LinearHydrostatics(const WamitHydrostatics& w);

  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;

  const LinearHydrostaticsParams& params() const { return p_; }
  // Global CG position at q0 (where O is at x_O0 with orientation θ0): x_G0 = x_O0 − A(θ0)ᵀ X_O.
  Vec3 ReferenceCgPosition() const;

 private:
  LinearHydrostaticsParams p_;
  Vec3 buoyancy_moment_about_O_ = Vec3::Zero();  // c0 × ρgV ẑ
};

// Weight of the body: −m g ẑ at the CG (no moment about the CG). Never ramped.
class GravityLoad final : public HullLoadModel {
 public:
  GravityLoad(double mass_kg, double g_m_s2);
  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;
  double weight_N() const { return weight_N_; }

 private:
  double weight_N_ = 0.0;
};

}  // namespace fps::engine
