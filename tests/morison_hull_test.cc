#include "engine/hull/morison_hull.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "engine/core/rotations.h"
#include "engine/hull/circular_segment.h"

// Allocation counter for the no-allocation test: counts operator new calls while armed. This test is
// its own executable, so the replacement affects nothing else. GCC 12 reports free() in the replaced
// delete as mismatched with the replaced new (-Wmismatched-new-delete false positive: both are
// malloc/free).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<int> g_allocations{0};
void CountAllocation() {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  CountAllocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t align) {
  CountAllocation();
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace fps::engine {
namespace {

constexpr double kRho = 1025.0;
constexpr double kG = 9.81;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Loads computed by different but exact routes (closed forms vs the strip sums): a few hundred
// roundings of terms of the size of the total at most.
constexpr double kExactTol = 1e-12;

// Central-difference stiffness with HydrostaticSteps defaults: truncation (δθ)²/6 · |f'''/f'| ≲ 2e-9
// for rotations (O(1) rad⁻² variations), zero for heave of wall-sided members; round-off
// eps |f| / (δ |f'|) ≲ 1e-10 (|f|/|f'| ≲ 100 m). 1e-7 keeps a margin and is still far below any
// modelling error (the brief asks for ≤ 1e-6 on heave and ≤ 0.5 % on roll).
constexpr double kFdStiffnessTol = 1e-7;

// --- fluid stubs -----------------------------------------------------------------------------

// Flat surface at z = eta; uniform velocity u and acceleration a below it, zero above.
class UniformField final : public FluidField {
 public:
  UniformField(Vec3 u, Vec3 a, double eta = 0.0) : u_(u), a_(a), eta_(eta) {}
  void Kinematics(std::span<const Vec3> p, double, FieldScale, std::span<Vec3> u,
                  std::span<Vec3> a) const override {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool wet = p[i].z() <= eta_;
      u[i] = wet ? u_ : Vec3::Zero();
      a[i] = wet ? a_ : Vec3::Zero();
    }
  }
  double Elevation(double, double, double, FieldScale) const override { return eta_; }

 private:
  Vec3 u_, a_;
  double eta_;
};

// Frozen cosine surface η = A cos(k x), no kinematics.
class CosineSurface final : public FluidField {
 public:
  CosineSurface(double amplitude_m, double k_rad_m) : a_(amplitude_m), k_(k_rad_m) {}
  void Kinematics(std::span<const Vec3> p, double, FieldScale, std::span<Vec3> u,
                  std::span<Vec3> a) const override {
    for (std::size_t i = 0; i < p.size(); ++i) u[i] = a[i] = Vec3::Zero();
  }
  double Elevation(double x, double, double, FieldScale) const override { return a_ * std::cos(k_ * x); }

 private:
  double a_, k_;
};

// --- helpers ---------------------------------------------------------------------------------

HullMemberSpec Member(const Vec3& a, const Vec3& b, double diameter, int strips) {
  HullMemberSpec m;
  m.end_a_body_m = a;
  m.end_b_body_m = b;
  m.diameter_m = diameter;
  m.strips = strips;
  return m;
}

// Vertical column at body (X, Y) from body height z_bottom to z_top.
HullMemberSpec Column(double X, double Y, double z_bottom, double z_top, double diameter, int strips) {
  return Member(Vec3(X, Y, z_bottom), Vec3(X, Y, z_top), diameter, strips);
}

RigidBodyState Pose(const Vec3& position, const Vec3& euler = Vec3::Zero()) {
  RigidBodyState s;
  s.position = position;
  s.euler = euler;
  return s;
}

Mat3 Rz(double psi) {
  Mat3 r;
  r << std::cos(psi), -std::sin(psi), 0, std::sin(psi), std::cos(psi), 0, 0, 0, 1;
  return r;
}

double RelErr(double got, double want) { return std::abs(got - want) / std::abs(want); }

// ---------------------------------------------------------------------------------------------
// Hydrostatics of one upright column: V = π D²/4 T, B at −T/2, A_wp = π D²/4, heave stiffness ρ g A_wp,
// roll/pitch stiffness ρ g (π D⁴/64 + V z_B) with z_B the centre of buoyancy relative to the CG.

constexpr double kColD = 12.0, kColT = 20.0, kColF = 15.0, kColZG = 5.0;

TEST(MorisonHullHydrostatics, UprightColumn) {
  const double R = 0.5 * kColD, A = kPi * R * R, V = A * kColT;
  // 35 strips of 1 m put a strip node exactly on the water line; 1 and 7 do not.
  for (int strips : {1, 7, 35}) {
    MorisonHull hull({Column(0, 0, -kColT - kColZG, kColF - kColZG, kColD, strips)}, kRho, kG, nullptr);
    const RigidBodyState pose = Pose(Vec3(0, 0, kColZG));
    const HullHydrostatics h = hull.StillWaterHydrostatics(pose);
    EXPECT_LT(RelErr(h.volume_m3, V), kExactTol) << strips;
    EXPECT_NEAR(h.centre_of_buoyancy_m.z(), -0.5 * kColT, kExactTol * kColT) << strips;
    EXPECT_NEAR(h.centre_of_buoyancy_m.head<2>().norm(), 0.0, kExactTol * kColT);
    EXPECT_LT(RelErr(h.waterplane_area_m2, A), kExactTol) << strips;
    EXPECT_LT(RelErr(h.force_N.z(), kRho * kG * V), kExactTol);
    EXPECT_LT(h.moment_Nm.norm(), kExactTol * kRho * kG * V * kColT);

    const Mat6 K = hull.StillWaterHydrostaticStiffness(pose);
    const double z_b = -0.5 * kColT - kColZG;  // relative to the CG
    const double c44 = kRho * kG * (kPi * std::pow(kColD, 4) / 64.0 + V * z_b);
    Mat6 expected = Mat6::Zero();
    expected(2, 2) = kRho * kG * A;
    expected(3, 3) = expected(4, 4) = c44;
    EXPECT_LT(RelErr(K(2, 2), kRho * kG * h.waterplane_area_m2), kFdStiffnessTol) << strips;
    EXPECT_LT(RelErr(K(3, 3), c44), kFdStiffnessTol) << strips;
    EXPECT_LT(RelErr(K(4, 4), c44), kFdStiffnessTol) << strips;
    EXPECT_LT((K - expected).cwiseAbs().maxCoeff(), kFdStiffnessTol * std::abs(c44)) << strips << "\n" << K;
    std::printf("strips %2d: K33 rel err %.1e, K44 rel err %.1e\n", strips,
                RelErr(K(2, 2), kRho * kG * A), RelErr(K(3, 3), c44));
  }
}

// A column heeled by finite angles (roll, pitch, yaw together) about the CG, the water plane crossing
// the walls only: in the column's frame the water line is Z' = h + g·(X, Y) above the keel (g the
// plane's slope, h its height on the axis), so V = π R² h, the centroid is at (X, Y) = R² g/(4h),
// Z' = h/2 + R² |g|²/(8h). Exact for any strip count.
TEST(MorisonHullHydrostatics, HeeledColumnMatchesObliqueCutClosedForm) {
  const double R = 0.5 * kColD;
  const Vec3 x_g(3.0, -2.0, kColZG);
  const double z_keel = -kColT - kColZG;
  for (const Vec3& euler : {Vec3(8.0, -5.0, 20.0), Vec3(-15.0, 0.0, -40.0), Vec3(0.0, 12.0, 0.0)}) {
    const Vec3 theta = euler * kDegToRad;
    const Mat3 A = GlobalToBody(theta);
    const Vec3 n = A.col(2);  // global ẑ in body components: the plane z = 0 is n · X = −z_G
    const double Z0 = -x_g.z() / n.z();
    const double h = Z0 - z_keel;
    const Eigen::Vector2d g(-n.x() / n.z(), -n.y() / n.z());
    ASSERT_GT(h - R * g.norm(), 0.0);                       // keel stays wet
    ASSERT_LT(h + R * g.norm(), kColT + kColF);             // top stays dry
    const double V = kPi * R * R * h;
    const Vec3 X_b(R * R * g.x() / (4 * h), R * R * g.y() / (4 * h),
                   z_keel + 0.5 * h + R * R * g.squaredNorm() / (8 * h));
    const Vec3 r_b = A.transpose() * X_b;
    const Vec3 F(0, 0, kRho * kG * V);
    const Vec3 M = r_b.cross(F);
    for (int strips : {1, 4, 20, 64}) {
      MorisonHull hull({Column(0, 0, z_keel, kColF - kColZG, kColD, strips)}, kRho, kG, nullptr);
      const HullHydrostatics hs = hull.StillWaterHydrostatics(Pose(x_g, theta));
      EXPECT_LT(RelErr(hs.volume_m3, V), kExactTol) << strips;
      EXPECT_LT((hs.centre_of_buoyancy_m - (x_g + r_b)).norm(), kExactTol * kColT) << strips;
      EXPECT_LT((hs.force_N - F).norm(), kExactTol * F.norm()) << strips;
      EXPECT_LT((hs.moment_Nm - M).norm(), kExactTol * F.norm() * kColT) << strips;
      // The cut ellipse: π R² / cos(heel), cos(heel) = n_z.
      EXPECT_LT(RelErr(hs.waterplane_area_m2, kPi * R * R / n.z()), kExactTol) << strips;
    }
  }
}

// Nonlinear restoring moment at a small roll θ vs the linear ρ g (I_wp + V z_B) θ: the difference is
// O(θ²) relative; measured order between θ = 2°, 1°, 0.5°.
TEST(MorisonHullHydrostatics, SmallHeelMomentApproachesLinearStiffnessAtSecondOrder) {
  const double R = 0.5 * kColD, V = kPi * R * R * kColT, z_b = -0.5 * kColT - kColZG;
  const double c44 = kRho * kG * (kPi * std::pow(kColD, 4) / 64.0 + V * z_b);
  MorisonHull hull({Column(0, 0, -kColT - kColZG, kColF - kColZG, kColD, 10)}, kRho, kG, nullptr);
  std::vector<double> err;
  for (double deg : {2.0, 1.0, 0.5}) {
    const double th = deg * kDegToRad;
    const HullHydrostatics h = hull.StillWaterHydrostatics(Pose(Vec3(0, 0, kColZG), Vec3(th, 0, 0)));
    err.push_back(std::abs(-h.moment_Nm.x() / th - c44) / c44);
  }
  const double order = std::log2(err[1] / err[2]);
  std::printf("heel 2/1/0.5 deg: rel dev from linear %.2e %.2e %.2e, order %.3f\n", err[0], err[1], err[2],
              order);
  EXPECT_LT(err[0], 5e-3);  // the brief's 0.5 % at 2°, which the O(θ²) term must already meet
  // Order 2 ± 0.05: the next term is O(θ⁴), at most (0.5 θ)² ~ 1e-4 relative to the θ² term.
  EXPECT_NEAR(order, 2.0, 0.05);
}

// Four columns (own waterplane inertia + parallel axis) and two submerged pontoons (volume and z_B
// only): C44 = C55 = ρ g (Σ (π D⁴/64 + A d²) + V z_B), C33 = ρ g Σ A. V z_B = Σ V_i (z_i − z_G) from the
// members' own geometry (overlaps are the model's: pontoon ends inside columns count twice).
constexpr double kSpacing = 30.0, kPontoonD = 8.0, kSemiZG = 2.0;
std::vector<HullMemberSpec> Semisub(int column_strips, double Ca_axial_columns = 0.0) {
  std::vector<HullMemberSpec> m;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      HullMemberSpec c = Column(sx * kSpacing, sy * kSpacing, -kColT - kSemiZG, kColF - kSemiZG, kColD,
                                column_strips);
      c.cap_a = true;  // keel
      c.cap_b = true;  // deck (dry)
      c.Ca_axial = Ca_axial_columns;
      m.push_back(c);
    }
  const double zp = -kColT + 0.5 * kPontoonD - kSemiZG;
  for (double sy : {-1.0, 1.0}) {
    HullMemberSpec p = Member(Vec3(-kSpacing, sy * kSpacing, zp), Vec3(kSpacing, sy * kSpacing, zp), kPontoonD, 12);
    p.cap_a = p.cap_b = false;  // ends inside the columns
    p.Ca_normal = 0.8;
    m.push_back(p);
  }
  return m;
}

TEST(MorisonHullHydrostatics, SemisubRollPitchHeaveStiffness) {
  const double Ac = 0.25 * kPi * kColD * kColD, Ap = 0.25 * kPi * kPontoonD * kPontoonD;
  const double Lp = 2 * kSpacing;
  const double Vc = Ac * kColT, Vp = Ap * Lp;
  const double zc = -0.5 * kColT - kSemiZG, zp = -kColT + 0.5 * kPontoonD - kSemiZG;
  const double V_zb = 4 * Vc * zc + 2 * Vp * zp;
  const double i_wp = 4 * (kPi * std::pow(kColD, 4) / 64.0 + Ac * kSpacing * kSpacing);
  const double c44 = kRho * kG * (i_wp + V_zb), c33 = kRho * kG * 4 * Ac;
  MorisonHull hull(Semisub(13), kRho, kG, nullptr);
  const RigidBodyState pose = Pose(Vec3(0, 0, kSemiZG));
  const HullHydrostatics h = hull.StillWaterHydrostatics(pose);
  EXPECT_LT(RelErr(h.volume_m3, 4 * Vc + 2 * Vp), kExactTol);
  const Mat6 K = hull.StillWaterHydrostaticStiffness(pose);
  EXPECT_LT(RelErr(K(2, 2), c33), kFdStiffnessTol);
  EXPECT_LT(RelErr(K(3, 3), c44), kFdStiffnessTol);
  EXPECT_LT(RelErr(K(4, 4), c44), kFdStiffnessTol);
  // Symmetric about both vertical planes: no heave–roll/pitch or roll–pitch coupling.
  for (auto [i, j] : {std::pair{2, 3}, {2, 4}, {3, 4}, {3, 2}, {4, 2}, {4, 3}})
    EXPECT_LT(std::abs(K(i, j)), kFdStiffnessTol * c44) << i << j;
  std::printf("semisub: C33 rel err %.1e, C44 %.1e, C55 %.1e\n", RelErr(K(2, 2), c33), RelErr(K(3, 3), c44),
              RelErr(K(4, 4), c44));
}

// Heeled and pitched semisub: the heave stiffness by finite differences equals ρ g times the analytic
// waterplane area (the four cut ellipses) from the geometry.
TEST(MorisonHullHydrostatics, HeaveStiffnessEqualsWaterplaneAreaWhenHeeled) {
  MorisonHull hull(Semisub(9), kRho, kG, nullptr);
  const RigidBodyState pose = Pose(Vec3(1.0, -2.0, kSemiZG + 0.7), Vec3(5.0, -3.0, 25.0) * kDegToRad);
  const HullHydrostatics h = hull.StillWaterHydrostatics(pose);
  const Mat6 K = hull.StillWaterHydrostaticStiffness(pose);
  const double cos_heel = GlobalToBody(pose.euler).col(2).z();
  EXPECT_LT(RelErr(h.waterplane_area_m2, 4 * 0.25 * kPi * kColD * kColD / cos_heel), kExactTol);
  EXPECT_LT(RelErr(K(2, 2), kRho * kG * h.waterplane_area_m2), kFdStiffnessTol);
}

// A horizontal pontoon with its axis on the water line: half the cylinder, centroid 2D/(3π) below
// the axis, waterplane D × L. Yawed, and away from the CG.
TEST(MorisonHullHydrostatics, HalfSubmergedPontoon) {
  const double D = 10.0, L = 40.0, R = 0.5 * D;
  const Vec3 x_g(5.0, 3.0, 4.0);
  const RigidBodyState pose = Pose(x_g, Vec3(0, 0, 30.0 * kDegToRad));
  for (int strips : {1, 10}) {
    MorisonHull hull({Member(Vec3(-10, 2, -4), Vec3(-10 + L, 2, -4), D, strips)}, kRho, kG, nullptr);
    const HullHydrostatics h = hull.StillWaterHydrostatics(pose);
    const Vec3 mid = x_g + Rz(30.0 * kDegToRad) * Vec3(-10 + 0.5 * L, 2, -4);
    EXPECT_NEAR(mid.z(), 0.0, 1e-14);
    EXPECT_LT(RelErr(h.volume_m3, 0.5 * kPi * R * R * L), kExactTol);
    EXPECT_NEAR(h.centre_of_buoyancy_m.z(), -2.0 * D / (3.0 * kPi), kExactTol * D);
    EXPECT_LT((h.centre_of_buoyancy_m.head<2>() - mid.head<2>()).norm(), kExactTol * L);
    EXPECT_LT(RelErr(h.waterplane_area_m2, D * L), kExactTol);
    const Mat6 K = hull.StillWaterHydrostaticStiffness(pose);
    EXPECT_LT(RelErr(K(2, 2), kRho * kG * D * L), kFdStiffnessTol);
  }
}

// Locally flat water planes in a wave: for a horizontal pontoon along x under η = A cos(k x) each
// cross-section is cut by the true surface, so the converged volume is ∫ R² a(−η(x)/R) dx; the strip
// value is the midpoint rule of that integral, second order in the strip length.
TEST(MorisonHullHydrostatics, WaveSurfaceVolumeConvergesAtSecondOrderInStrips) {
  const double D = 10.0, R = 0.5 * D, amp = 2.0, k = 2 * kPi / 100.0, L = 75.0;
  const CosineSurface sea(amp, k);
  // Reference: composite 16-point Gauss with 200 panels of a smooth integrand (|η| < R).
  const auto& rule = segment_detail::StripRule();
  double v_ref = 0.0;
  const int panels = 200;
  for (int p = 0; p < panels; ++p) {
    const double h = L / panels, mid = (p + 0.5) * h;
    for (int q = 0; q < segment_detail::kStripGaussPoints; ++q) {
      const double x = mid + 0.5 * h * rule.x[q];
      v_ref += 0.5 * h * rule.w[q] * R * R * SegmentAreaUnit(-amp * std::cos(k * x) / R);
    }
  }
  std::vector<double> err;
  for (int strips : {4, 8, 16, 32, 64}) {
    MorisonHull hull({Member(Vec3(0, 0, 0), Vec3(L, 0, 0), D, strips)}, kRho, kG, &sea);
    const HullHydrostatics h = hull.Hydrostatics(Pose(Vec3::Zero()), LoadContext{});
    err.push_back(std::abs(h.volume_m3 - v_ref) / v_ref);
  }
  std::printf("wave volume rel err, strips 4..64:");
  for (double e : err) std::printf(" %.2e", e);
  const double order = std::log2(err[3] / err[4]);
  std::printf("  order(32->64) %.3f\n", order);
  EXPECT_NEAR(order, 2.0, 0.05);  // midpoint rule; the next term is O(dl⁴)
  EXPECT_LT(err[4], 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Morison loads

// A fixed vertical column in a uniform current U: F = ½ ρ Cd D U² T over the submerged length T,
// applied at mid-draft (moment arm −T/2 − z_G about the CG); 7 strips put the water line inside one.
TEST(MorisonHullLoads, DragOnFixedColumnInUniformCurrent) {
  const double Cd = 1.2, U = 1.5;
  for (double dir_deg : {0.0, 30.0}) {
    const Vec3 dir(std::cos(dir_deg * kDegToRad), std::sin(dir_deg * kDegToRad), 0);
    const UniformField sea(U * dir, Vec3::Zero());
    HullMemberSpec c = Column(0, 0, -kColT - kColZG, kColF - kColZG, kColD, 7);
    c.Cd_normal = Cd;
    MorisonHull hull({c}, kRho, kG, &sea, MorisonParts::kHydrodynamic);
    HullLoads loads;
    hull.Add(Pose(Vec3(0, 0, kColZG)), LoadContext{}, loads);
    const double F = 0.5 * kRho * Cd * kColD * U * U * kColT;
    EXPECT_LT((loads.force - F * dir).norm(), kExactTol * F);
    const Vec3 M = Vec3(0, 0, -0.5 * kColT - kColZG).cross(F * dir);
    EXPECT_LT((loads.moment - M).norm(), kExactTol * F * kColT);
  }
}

// Uniformly accelerating fluid a: horizontal ρ (1 + Ca) V a_h; vertical ρ V a_z (Froude–Krylov) plus the
// keel cap's diffraction ρ Ca_axial (π D³/12) a_z; the deck cap is dry.
TEST(MorisonHullLoads, InertiaInUniformlyAcceleratingFlow) {
  const Vec3 a(0.3, -0.2, 0.1);
  const UniformField sea(Vec3::Zero(), a);
  HullMemberSpec c = Column(0, 0, -kColT - kColZG, kColF - kColZG, kColD, 7);
  c.Ca_normal = 0.9;
  c.Ca_axial = 0.5;
  MorisonHull hull({c}, kRho, kG, &sea, MorisonParts::kHydrodynamic);
  HullLoads loads;
  hull.Add(Pose(Vec3(0, 0, kColZG)), LoadContext{}, loads);
  const double V = 0.25 * kPi * kColD * kColD * kColT;
  const Vec3 F(kRho * (1 + 0.9) * V * a.x(), kRho * (1 + 0.9) * V * a.y(),
               kRho * V * a.z() + kRho * 0.5 * kPi * std::pow(kColD, 3) / 12.0 * a.z());
  EXPECT_LT((loads.force - F).norm(), kExactTol * F.norm());
}

// Froude–Krylov consistency: a fully submerged member (any inclination, Ca = 0, caps closed or open)
// in a uniform acceleration gets exactly ρ V a, at its centre.
TEST(MorisonHullLoads, FroudeKrylovOfSubmergedMemberIsRhoVA) {
  const Vec3 a(0.4, -0.25, 0.15);
  const UniformField sea(Vec3::Zero(), a);
  const Vec3 pa(-10, -3, -30), pb(8, 5, -15);
  const double D = 4.0, V = 0.25 * kPi * D * D * (pb - pa).norm();
  for (bool caps : {true, false}) {
    HullMemberSpec m = Member(pa, pb, D, 9);
    m.Ca_normal = 0.0;
    m.cap_a = m.cap_b = caps;
    m.Cd_axial = 0.7;  // no flow: no drag
    MorisonHull hull({m}, kRho, kG, &sea, MorisonParts::kHydrodynamic);
    HullLoads loads;
    hull.Add(Pose(Vec3::Zero()), LoadContext{}, loads);
    const Vec3 F = kRho * V * a;
    EXPECT_LT((loads.force - F).norm(), kExactTol * F.norm());
    EXPECT_LT((loads.moment - (0.5 * (pa + pb)).cross(F)).norm(), kExactTol * F.norm() * pa.norm());
    EXPECT_EQ(loads.added_mass, Mat6::Zero());
  }
}

// Added mass of a column at (X, Y) off the CG, wet over z ∈ [z1, z2] (relative to the CG), line
// density m' = ρ Ca A: M = m' ∫ Jᵀ P J dz with J = [I, −[r]×], P = diag(1, 1, 0), i.e.
//   M11 = M22 = m'T, M15 = m'∫z, M24 = −m'∫z, M16 = −m'YT, M26 = m'XT, M44 = M55 = m'∫z²,
//   M46 = −m'X∫z, M56 = −m'Y∫z, M66 = m'(X² + Y²)T;
// the keel cap adds m_c (0,0,1,Y,−X,0)ᵀ(0,0,1,Y,−X,0) with m_c = ρ Ca_axial π D³/12.
TEST(MorisonHullLoads, AddedMassMatrixOfOffsetColumn) {
  const double X = 15.0, Y = -8.0, D = 9.0, T = 18.0, F = 6.0, zg = 3.0, Ca = 0.95, Ca_ax = 0.6;
  HullMemberSpec c = Column(X, Y, -T - zg, F - zg, D, 9);
  c.Ca_normal = Ca;
  c.Ca_axial = Ca_ax;
  MorisonHull hull({c}, kRho, kG, nullptr);
  const double mp = kRho * Ca * 0.25 * kPi * D * D;
  const double z1 = -T - zg, z2 = -zg;
  const double i0 = T, i1 = 0.5 * (z2 * z2 - z1 * z1), i2 = (z2 * z2 * z2 - z1 * z1 * z1) / 3.0;
  Mat6 M = Mat6::Zero();
  M(0, 0) = M(1, 1) = mp * i0;
  M(0, 4) = mp * i1;
  M(1, 3) = -mp * i1;
  M(0, 5) = -mp * Y * i0;
  M(1, 5) = mp * X * i0;
  M(3, 3) = M(4, 4) = mp * i2;
  M(3, 5) = -mp * X * i1;
  M(4, 5) = -mp * Y * i1;
  M(5, 5) = mp * (X * X + Y * Y) * i0;
  Eigen::Matrix<double, 6, 1> row;
  row << 0, 0, 1, Y, -X, 0;
  const double mc = kRho * Ca_ax * kPi * D * D * D / 12.0;
  Mat6 upper = M;
  M = upper + upper.transpose() - Mat6(upper.diagonal().asDiagonal());
  M += mc * row * row.transpose();

  const RigidBodyState pose = Pose(Vec3(0, 0, zg));
  const Mat6 got = hull.StillWaterAddedMass(pose);
  EXPECT_LT((got - M).cwiseAbs().maxCoeff(), kExactTol * M.cwiseAbs().maxCoeff()) << got << "\n\n" << M;
  EXPECT_EQ(got, got.transpose());  // assembled symmetric by construction, bit for bit
  // The same from Add with zero velocity in still water.
  HullLoads loads;
  hull.Add(pose, LoadContext{}, loads);
  EXPECT_EQ(loads.added_mass, got);
  // Positive semi-definite.
  Eigen::SelfAdjointEigenSolver<Mat6> eig(got);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -kExactTol * eig.eigenvalues().maxCoeff());
}

// Semisub heave added mass = Σ over members: pontoons ρ Ca_p A_p L_p (their full normal added mass is
// vertical when horizontal) + four keel caps ρ Ca_axial π D³/12; columns' normal added mass has no
// vertical part.
TEST(MorisonHullLoads, HeaveAddedMassIsTheSumOverMembers) {
  MorisonHull hull(Semisub(11, 0.64), kRho, kG, nullptr);
  const Mat6 M = hull.StillWaterAddedMass(Pose(Vec3(0, 0, kSemiZG)));
  const double Ap = 0.25 * kPi * kPontoonD * kPontoonD;
  const double a33 = 2 * kRho * 0.8 * Ap * 2 * kSpacing + 4 * kRho * 0.64 * kPi * std::pow(kColD, 3) / 12.0;
  EXPECT_LT(RelErr(M(2, 2), a33), kExactTol);
  // Surge: four columns over the draft (Ca 1) and no pontoon contribution (axial, Ca_axial 0, caps open).
  const double a11 = 4 * kRho * 1.0 * 0.25 * kPi * kColD * kColD * kColT;
  EXPECT_LT(RelErr(M(0, 0), a11), kExactTol);
  // Sway: columns plus the pontoons' normal added mass.
  EXPECT_LT(RelErr(M(1, 1), a11 + 2 * kRho * 0.8 * Ap * 2 * kSpacing), kExactTol);
}

// A body moving in still water: drag opposes the strip velocity v + ω_g × r. Translation v: on a
// column at the CG, F_h = −½ ρ Cd D T |v_h| v_h, keel-cap axial drag −½ ρ Cd_axial A |v_z| v_z.
// Yaw rate Ω on a column at (d, 0): F_y = −½ ρ Cd D T |Ω d| Ω d, M_z = d F_y, and the centripetal part
// of the added-mass reaction pushes outwards: F_x = ρ Ca V Ω² d.
TEST(MorisonHullLoads, MovingBodyInStillWater) {
  const double Cd = 1.1, Cd_ax = 2.0, Ca = 0.7, A = 0.25 * kPi * kColD * kColD;
  {
    HullMemberSpec c = Column(0, 0, -kColT - kColZG, kColF - kColZG, kColD, 7);
    c.Cd_normal = Cd;
    c.Cd_axial = Cd_ax;
    MorisonHull hull({c}, kRho, kG, nullptr, MorisonParts::kHydrodynamic);
    RigidBodyState s = Pose(Vec3(0, 0, kColZG));
    s.velocity = Vec3(1.2, -0.7, 0.4);
    HullLoads loads;
    hull.Add(s, LoadContext{}, loads);
    const Vec3 vh(s.velocity.x(), s.velocity.y(), 0);
    Vec3 F = -0.5 * kRho * Cd * kColD * kColT * vh.norm() * vh;
    F.z() = -0.5 * kRho * Cd_ax * A * std::abs(s.velocity.z()) * s.velocity.z();
    EXPECT_LT((loads.force - F).norm(), kExactTol * F.norm());
    EXPECT_LT(loads.force.dot(s.velocity), 0.0);
  }
  {
    const double d = 25.0, Omega = 0.05;
    HullMemberSpec c = Column(d, 0, -kColT - kColZG, kColF - kColZG, kColD, 7);
    c.Cd_normal = Cd;
    c.Ca_normal = Ca;
    MorisonHull hull({c}, kRho, kG, nullptr, MorisonParts::kHydrodynamic);
    RigidBodyState s = Pose(Vec3(0, 0, kColZG));
    s.omega = Vec3(0, 0, Omega);
    HullLoads loads;
    hull.Add(s, LoadContext{}, loads);
    const double vt = Omega * d;
    const double Fy = -0.5 * kRho * Cd * kColD * kColT * vt * vt;
    const double Fx = kRho * Ca * A * kColT * Omega * Omega * d;
    EXPECT_LT(std::abs(loads.force.y() - Fy), kExactTol * std::abs(Fy));
    EXPECT_LT(std::abs(loads.force.x() - Fx), kExactTol * std::abs(Fx));
    EXPECT_LT(std::abs(loads.moment.z() - d * Fy), kExactTol * std::abs(d * Fy));
  }
}

// Yawing the whole situation (body pose, velocity, current, fluid acceleration) by ψ about the vertical
// rotates the loads: F' = R F, M' = R M, A' = diag(R, R) A diag(R, R)ᵀ. Body-frame ω is unchanged, and
// a yaw ψ composes with any (roll, pitch, yaw) as β + ψ (yaw is applied first about the global Z).
TEST(MorisonHullLoads, YawRotationInvariance) {
  std::vector<HullMemberSpec> members;
  HullMemberSpec col = Column(12, -5, -18, 6, 8, 9);
  col.Cd_axial = 1.5;
  col.Ca_axial = 0.6;
  members.push_back(col);
  HullMemberSpec brace = Member(Vec3(12, -5, -10), Vec3(-9, 7, -1), 2.5, 11);  // crosses the surface
  brace.Cd_normal = 0.9;
  members.push_back(brace);
  HullMemberSpec pontoon = Member(Vec3(-15, -12, -2), Vec3(20, -10, -3), 6, 10);  // partly wet
  pontoon.Ca_axial = 0.3;
  pontoon.Cd_axial = 0.8;
  members.push_back(pontoon);
  const Vec3 U(0.8, 0.4, 0.05), a(0.1, 0.05, -0.02);
  RigidBodyState s = Pose(Vec3(4, -2, 1), Vec3(3.0, -2.0, 10.0) * kDegToRad);
  s.velocity = Vec3(0.5, -0.3, 0.2);
  s.omega = Vec3(0.01, -0.02, 0.03);

  const UniformField sea0(U, a, 0.3);
  MorisonHull hull0(members, kRho, kG, &sea0);
  HullLoads l0;
  hull0.Add(s, LoadContext{}, l0);

  const double psi = 37.0 * kDegToRad;
  const Mat3 R = Rz(psi);
  const UniformField sea1(R * U, R * a, 0.3);
  MorisonHull hull1(members, kRho, kG, &sea1);
  RigidBodyState s1 = s;
  s1.position = R * s.position;
  s1.euler.z() += psi;
  s1.velocity = R * s.velocity;
  HullLoads l1;
  hull1.Add(s1, LoadContext{}, l1);

  Mat6 Q = Mat6::Zero();
  Q.block<3, 3>(0, 0) = R;
  Q.block<3, 3>(3, 3) = R;
  EXPECT_LT((l1.force - R * l0.force).norm(), kExactTol * l0.force.norm());
  EXPECT_LT((l1.moment - R * l0.moment).norm(), kExactTol * l0.moment.norm());
  EXPECT_LT((l1.added_mass - Q * l0.added_mass * Q.transpose()).cwiseAbs().maxCoeff(),
            kExactTol * l0.added_mass.cwiseAbs().maxCoeff());
  EXPECT_GT(l0.force.norm(), 0.0);
}

// kAll = kBuoyancy + kHydrodynamic (accumulated in the same order).
TEST(MorisonHullLoads, PartsAddUp) {
  const UniformField sea(Vec3(0.6, 0.1, 0), Vec3(0.05, 0, 0.02), 0.2);
  MorisonHull hull(Semisub(8, 0.5), kRho, kG, &sea);
  RigidBodyState s = Pose(Vec3(1, 2, kSemiZG), Vec3(2.0, 1.0, 5.0) * kDegToRad);
  s.velocity = Vec3(0.2, 0.1, -0.1);
  s.omega = Vec3(0.01, 0.02, -0.01);
  HullLoads all, parts;
  hull.AddParts(s, LoadContext{}, MorisonParts::kAll, all);
  hull.AddParts(s, LoadContext{}, MorisonParts::kBuoyancy, parts);
  hull.AddParts(s, LoadContext{}, MorisonParts::kHydrodynamic, parts);
  EXPECT_LT((all.force - parts.force).norm(), 4 * kEps * all.force.norm());
  EXPECT_LT((all.moment - parts.moment).norm(), 4 * kEps * (all.moment.norm() + all.force.norm() * 30));
  EXPECT_EQ(all.added_mass, parts.added_mass);
}

// Add, HydrostaticStiffness and StillWaterAddedMass do not allocate (work arrays sized at construction).
TEST(MorisonHullLoads, NoAllocationInAdd) {
  const UniformField sea(Vec3(0.6, 0.1, 0), Vec3(0.05, 0, 0.02), 0.2);
  MorisonHull hull(Semisub(8, 0.5), kRho, kG, &sea);
  RigidBodyState s = Pose(Vec3(1, 2, kSemiZG), Vec3(2.0, 1.0, 5.0) * kDegToRad);
  s.velocity = Vec3(0.2, 0.1, -0.1);
  HullLoads loads;
  hull.Add(s, LoadContext{}, loads);  // warm-up (static Gauss rule)
  g_allocations = 0;
  g_count_allocations = true;
  for (int i = 0; i < 10; ++i) hull.Add(s, LoadContext{}, loads);
  const Mat6 K = hull.HydrostaticStiffness(s, LoadContext{});
  const Mat6 M = hull.StillWaterAddedMass(s);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(K(2, 2), 0.0);
  EXPECT_GT(M(0, 0), 0.0);
}

TEST(CheckHullMembers, ReportsEveryProblemWithItsPath) {
  HullMemberSpec bad = Member(Vec3(1, 2, 3), Vec3(1, 2, 3), -1.0, 0);
  bad.Cd_normal = -0.1;
  const std::vector<HullMemberSpec> members = {Column(0, 0, -10, 5, 3, 4), bad};
  const std::vector<InputProblem> p = CheckHullMembers(members, "hull.members");
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].path, "hull.members[1].end_b_body_m");
  EXPECT_EQ(p[1].path, "hull.members[1].diameter_m");
  EXPECT_EQ(p[2].path, "hull.members[1].Cd_normal");
  EXPECT_EQ(p[3].path, "hull.members[1].strips");
}

}  // namespace
}  // namespace fps::engine
