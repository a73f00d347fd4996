// SeabedBlocksStale (engine/coupling/stc_seabed_stale.h), the seabed refresh test of strong
// coupling (StcOptions::seabed_tangent_refresh), against its plain form: every node, K formed where
// the node is below the seabed, max_ab |K − kt|_ab > (η w_m) m_u by Eigen's cwiseAbs().maxCoeff()
// (the form StrongCoupling used before session 21). The same verdict on random lines whose
// grounded part, touchdown crossings, lifted-off nodes with a stored block and node counts around
// the four-node scan's groups cover each path; both verdicts must occur often, or the test
// would prove nothing.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/stc_seabed_stale.h"
#include "engine/environment/airy_kernels.h"

namespace fps::engine {
namespace {

// Fixed-seed generator, our own [lo, hi) mapping (the standard distributions are not portable).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
  }
  int Int(int lo, int hi) { return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo)); }

 private:
  std::mt19937_64 engine_;
};

struct Line {
  SeabedModel sb;
  int nu = 0;
  std::vector<double> contact, band;  // per line node j = 0 .. nu + 1
  std::vector<double> d, v, mass;     // per unknown node u
  std::vector<Mat3> kt;
  std::vector<std::uint8_t> nonzero;
  int end = 0;
  TangentWeights w;
  double eta = 0.1;
};

// The plain form.
bool ReferenceStale(const Line& L) {
  for (int u = 0; u < L.nu; ++u) {
    Mat3 K = Mat3::Zero();
    if (L.d[3 * u + 2] < L.sb.z_m) {
      Vec3 g = Vec3::Zero();
      EvaluateSeabedNode(L.sb, L.contact[u + 1], Vec3(L.d[3 * u], L.d[3 * u + 1], L.d[3 * u + 2]),
                         Vec3(L.v[3 * u], L.v[3 * u + 1], L.v[3 * u + 2]), &g, &L.w, &K, L.band[u + 1]);
    }
    if ((K - L.kt[u]).cwiseAbs().maxCoeff() > L.eta * L.w.mass * L.mass[u]) return true;
  }
  return false;
}

// A line: a grounded part [0, ng) near the seabed (resting penetration ~ the band), the rest
// suspended, a few suspended nodes dipping below; the stored blocks from a state a Newton correction
// away (nodes move by up to `move` m, velocities by up to 0.1 m/s; a third of the lines by 1e-7 m and 1e-4 m/s), so nodes cross the touchdown band
// and the seabed itself both ways.
Line RandomLine(Rng& rng) {
  Line L;
  L.sb.z_m = -100.0;
  L.sb.friction_coefficient = rng.Int(0, 2) == 0 ? 0.0 : 0.6;
  L.sb.smoothing_fraction = 1.0;
  L.nu = rng.Int(1, 40);
  const int nn = L.nu + 2;
  L.contact.resize(nn);
  L.band.resize(nn);
  for (int j = 0; j < nn; ++j) {
    L.contact[j] = rng.Uniform(0.5, 5.0);
    L.band[j] = rng.Int(0, 4) == 0 ? 0.0 : rng.Uniform(1e-3, 5e-3);
  }
  L.w.mass = 1.0 / (0.25 * 0.01 * 0.01);
  L.w.inertia_x = 1.0;
  L.w.force_x = 1.0;
  L.w.force_v = 0.5 / (0.25 * 0.01);
  L.eta = 0.1;
  const int ng = rng.Int(0, L.nu + 1);
  // A third of the lines barely move (no node crosses the seabed: the verdict is the limits').
  const bool still = rng.Int(0, 3) == 0;
  const double move = still ? 1e-7 : rng.Uniform(1e-4, 8e-3);
  const double dv = still ? 1e-4 : 0.1;
  std::vector<double> d0(3 * L.nu), v0(3 * L.nu);
  L.d.resize(3 * L.nu);
  L.v.resize(3 * L.nu);
  L.mass.resize(L.nu);
  for (int u = 0; u < L.nu; ++u) {
    const bool grounded = u < ng || rng.Int(0, 8) == 0;
    for (int c = 0; c < 3; ++c) {
      d0[3 * u + c] = c < 2 ? rng.Uniform(-50.0, 50.0) : (grounded ? L.sb.z_m - rng.Uniform(-3e-3, 6e-3)
                                                                      : L.sb.z_m + rng.Uniform(0.01, 50.0));
      v0[3 * u + c] = rng.Uniform(-0.05, 0.05);
      L.d[3 * u + c] = d0[3 * u + c] + (c == 2 && grounded ? rng.Uniform(-move, move) : rng.Uniform(-move, move) * 0.1);
      L.v[3 * u + c] = v0[3 * u + c] + rng.Uniform(-dv, dv);
    }
    // Limits from 1 to 1e8 N/m, around the blocks' changes (w_x kA ~ 1.5e6 .. 1.5e7 N/m).
    L.mass[u] = std::pow(10.0, rng.Uniform(0.0, 8.0)) / (L.eta * L.w.mass);
  }
  // The store (as StrongCoupling's after a tangent).
  L.kt.assign(L.nu, Mat3::Zero());
  L.nonzero.assign(L.nu, 0);
  L.end = 0;
  for (int u = 0; u < L.nu; ++u) {
    if (!(d0[3 * u + 2] < L.sb.z_m)) continue;
    Vec3 g = Vec3::Zero();
    EvaluateSeabedNode(L.sb, L.contact[u + 1], Vec3(d0[3 * u], d0[3 * u + 1], d0[3 * u + 2]),
                       Vec3(v0[3 * u], v0[3 * u + 1], v0[3 * u + 2]), &g, &L.w, &L.kt[u], L.band[u + 1]);
    L.nonzero[u] = !L.kt[u].isZero(0.0);
    if (L.nonzero[u]) L.end = u + 1;
  }
  return L;
}

bool FastStale(const Line& L) {
  return SeabedBlocksStale(L.sb, L.contact.data(), [&L](int j) { return L.band[j]; }, L.nu, L.d.data(), L.v.data(),
                           L.w, L.eta, L.mass.data(), L.kt.data(), L.nonzero.data(), L.end);
}

TEST(StcSeabedStale, SameVerdictAsThePlainForm) {
  Rng rng(20261214);
  int stale = 0, fresh = 0, lifted = 0, dipped = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Line L = RandomLine(rng);
    const bool ref = ReferenceStale(L);
    ASSERT_EQ(FastStale(L), ref) << "trial " << trial << " nu " << L.nu << " end " << L.end;
    (ref ? stale : fresh) += 1;
    for (int u = 0; u < L.nu; ++u) {
      const bool below = L.d[3 * u + 2] < L.sb.z_m;
      if (!below && L.nonzero[u]) ++lifted;
      if (below && u >= L.end) ++dipped;
    }
  }
  std::printf("stale %d, not stale %d; lifted-off blocks %d, nodes found by the scan %d\n", stale, fresh, lifted,
              dipped);
  // Both verdicts, and the paths of lifted-off blocks and of nodes found by the four-node scan.
  EXPECT_GT(stale, 2000);
  EXPECT_GT(fresh, 2000);
  EXPECT_GT(lifted, 1000);
  EXPECT_GT(dipped, 1000);
}

// The friction-free form reads the blocks' zz entries alone (a friction-free store's blocks are zero
// elsewhere: RandomLine's are EvaluateSeabedNode's, checked here).
bool NormalsStale(const Line& L, std::vector<double>* fn) {
  fn->assign(L.nu, std::nan(""));
  std::vector<double> kzz(L.nu);
  for (int u = 0; u < L.nu; ++u) {
    Mat3 off = L.kt[u];
    kzz[u] = off(2, 2);
    off(2, 2) = 0.0;
    EXPECT_TRUE(off.isZero(0.0)) << "u " << u;
  }
  std::vector<double> k_now(L.nu);
  return SeabedNormalsStale(L.sb, L.contact.data(), L.band.data(), L.nu, L.d.data(), L.v.data(), L.w, L.eta,
                            L.mass.data(), kzz.data(), L.end, fn->data(), k_now.data());
}

// The friction-free form (SeabedNormalsStale) on the friction-free random lines: the plain form's
// verdict, and, when not stale, at every node below the seabed the normal force whose subtraction
// from G_z gives EvaluateSeabedNode's G_z bit for bit (G_z from an arbitrary value and from -0.0);
// on every instruction set this machine has (SeabedNodesZZ's lanes or its scalar loop).
class StcSeabedStaleIsa : public ::testing::TestWithParam<VectorIsa> {
 protected:
  void SetUp() override {
    if (!VectorIsaSupported(GetParam())) GTEST_SKIP() << VectorIsaName(GetParam()) << " not supported here";
    saved_ = ActiveVectorIsa();
    ASSERT_TRUE(SetVectorIsa(GetParam()));
  }
  void TearDown() override {
    if (VectorIsaSupported(GetParam())) SetVectorIsa(saved_);
  }
  VectorIsa saved_ = VectorIsa::kBaseline;
};

TEST_P(StcSeabedStaleIsa, FrictionFreeFormSameVerdictAndNormalForces) {
  Rng rng(20261215);
  int stale = 0, fresh = 0, pushed = 0, unpushed = 0;
  std::vector<double> fn;
  for (int trial = 0; trial < 40000 && (stale < 3000 || fresh < 3000); ++trial) {
    Line L = RandomLine(rng);
    if (L.sb.friction_coefficient > 0.0) continue;
    const bool ref = ReferenceStale(L);
    ASSERT_EQ(NormalsStale(L, &fn), ref) << "trial " << trial << " nu " << L.nu << " end " << L.end;
    (ref ? stale : fresh) += 1;
    if (ref) continue;
    for (int u = 0; u < L.nu; ++u) {
      if (!(L.d[3 * u + 2] < L.sb.z_m)) continue;
      const Vec3 x(L.d[3 * u], L.d[3 * u + 1], L.d[3 * u + 2]), v(L.v[3 * u], L.v[3 * u + 1], L.v[3 * u + 2]);
      for (const double g0 : {rng.Uniform(-1e5, 1e5), -0.0}) {
        Vec3 g(1.0, 2.0, g0);
        EvaluateSeabedNode(L.sb, L.contact[u + 1], x, v, &g, nullptr, nullptr, L.band[u + 1]);
        const double mine = g0 - fn[u];
        ASSERT_EQ(std::signbit(mine), std::signbit(g(2))) << "trial " << trial << " u " << u;
        ASSERT_EQ(mine, g(2)) << "trial " << trial << " u " << u;
        ASSERT_EQ(g(0), 1.0);
      }
      (fn[u] > 0.0 ? pushed : unpushed) += 1;
    }
  }
  std::printf("stale %d, not stale %d; nodes pushed up %d, below without force %d\n", stale, fresh, pushed,
              unpushed);
  EXPECT_GT(stale, 2000);
  EXPECT_GT(fresh, 2000);
  EXPECT_GT(pushed, 5000);
  EXPECT_GT(unpushed, 100);  // rising nodes whose damping cancels the spring (f_n <= 0)
}

// SeabedNodesZZ against SeabedNodeZZ node by node, bit for bit (k and f_n, their signs included):
// random lines of 1-41 nodes (every tail length of the four-node groups) whose nodes sit above the
// seabed, inside the touchdown band, beyond it, exactly on the seabed or the band's edge, with a
// zero band (the sharp law), rising fast enough that the damping cancels the spring (f_n <= 0), or
// at a NaN height or velocity.
TEST_P(StcSeabedStaleIsa, NodesInLanesGiveTheNodeByNodeBits) {
  Rng rng(20261216);
  SeabedModel sb;
  sb.z_m = -100.0;
  const double wx = 1.0, wv = 0.5 / (0.25 * 0.01);
  int counts[6] = {0, 0, 0, 0, 0, 0};  // above, in band, beyond band, f_n <= 0 below, NaN, forced
  for (int trial = 0; trial < 20000; ++trial) {
    const int nu = rng.Int(1, 42);
    std::vector<double> contact(nu + 2), band(nu + 2), d(3 * nu), v(3 * nu), k(nu, -1.0), fn(nu, -1.0);
    for (int j = 0; j < nu + 2; ++j) {
      contact[j] = rng.Uniform(0.5, 5.0);
      band[j] = rng.Int(0, 4) == 0 ? 0.0 : rng.Uniform(1e-3, 5e-3);
    }
    for (int u = 0; u < nu; ++u) {
      const double b = band[u + 1];
      double p = 0.0;
      switch (rng.Int(0, 7)) {
        case 0: p = -rng.Uniform(0.0, 1.0); break;
        case 1: p = rng.Uniform(0.0, 1.0) * b; break;
        case 2: p = b + rng.Uniform(0.0, 0.01); break;
        case 3: p = 0.0; break;
        case 4: p = b; break;
        case 5: p = rng.Uniform(0.0, 0.01); break;
        default: p = std::nan(""); break;
      }
      d[3 * u] = rng.Uniform(-50.0, 50.0);
      d[3 * u + 1] = rng.Uniform(-50.0, 50.0);
      d[3 * u + 2] = sb.z_m - p;
      for (int c = 0; c < 3; ++c) v[3 * u + c] = rng.Uniform(-0.05, 0.05);
      if (rng.Int(0, 4) == 0) v[3 * u + 2] = rng.Uniform(0.0, 0.2);  // rising: damping against the spring
      if (rng.Int(0, 50) == 0) v[3 * u + 2] = std::nan("");
    }
    SeabedNodesZZ(sb, contact.data(), band.data(), d.data(), v.data(), nu, wx, wv, k.data(), fn.data());
    for (int u = 0; u < nu; ++u) {
      double f_ref = -1.0;
      const double k_ref =
          SeabedNodeZZ(sb, contact[u + 1], d[3 * u + 2], v[3 * u + 2], band[u + 1], wx, wv, &f_ref);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(k[u]), std::bit_cast<std::uint64_t>(k_ref))
          << "trial " << trial << " u " << u << ": " << k[u] << " vs " << k_ref;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(fn[u]), std::bit_cast<std::uint64_t>(f_ref))
          << "trial " << trial << " u " << u << ": " << fn[u] << " vs " << f_ref;
      const double p = sb.z_m - d[3 * u + 2];
      if (std::isnan(p) || std::isnan(v[3 * u + 2]))
        ++counts[4];
      else if (!(p > 0.0))
        ++counts[0];
      else if (!(f_ref > 0.0))
        ++counts[3];
      else
        ++counts[p < band[u + 1] ? 1 : 2], ++counts[5];
    }
  }
  std::printf("%s: above %d, in the band %d, beyond it %d, below without force %d, NaN %d\n",
              VectorIsaName(ActiveVectorIsa()), counts[0], counts[1], counts[2], counts[3], counts[4]);
  for (int c = 0; c < 5; ++c) EXPECT_GT(counts[c], 1000) << "case " << c;
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, StcSeabedStaleIsa,
                         ::testing::Values(VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512),
                         [](const ::testing::TestParamInfo<VectorIsa>& i) {
                           return std::string(VectorIsaName(i.param));
                         });

// A line with no stored block and every node suspended is never stale; one node dipping below,
// at any position (inside a group of four or in the tail), makes it stale when its block exceeds
// the limit and not when the limit is above it.
TEST(StcSeabedStale, OneDippingNodeAnywhere) {
  for (int nu = 1; nu <= 11; ++nu) {
    for (int dip = -1; dip < nu; ++dip) {
      Line L;
      L.sb.z_m = -100.0;
      L.nu = nu;
      L.contact.assign(nu + 2, 1.0);
      L.band.assign(nu + 2, 0.0);
      L.d.assign(3 * nu, 0.0);
      L.v.assign(3 * nu, 0.0);
      L.mass.assign(nu, 1.0);
      L.kt.assign(nu, Mat3::Zero());
      L.nonzero.assign(nu, 0);
      L.w.mass = 1.0;
      L.w.force_x = 1.0;
      L.w.force_v = 1.0;
      L.eta = 0.1;
      for (int u = 0; u < nu; ++u) L.d[3 * u + 2] = u == dip ? L.sb.z_m - 0.01 : L.sb.z_m + 1.0;
      // K_22 = w_x kA + w_v cA = 3e6 + 3e5 N/m at the dipping node (sharp law, at rest).
      EXPECT_EQ(FastStale(L), dip >= 0) << "nu " << nu << " dip " << dip;
      EXPECT_EQ(ReferenceStale(L), dip >= 0);
      for (double& m : L.mass) m = 4e7;  // limit 0.1 × 4e7 = 4e6 > 3.3e6: not stale
      EXPECT_FALSE(FastStale(L)) << "nu " << nu << " dip " << dip;
      EXPECT_FALSE(ReferenceStale(L));
      std::vector<double> fn;
      EXPECT_FALSE(NormalsStale(L, &fn));
      // f_n = kA p = 3e6 × 0.01 = 3e4 N at the dipping node (at rest, sharp law), in its operations.
      if (dip >= 0) {
        EXPECT_EQ(fn[dip], 3e6 * (L.sb.z_m - L.d[3 * dip + 2]));
      }
    }
  }
}

}  // namespace
}  // namespace fps::engine
