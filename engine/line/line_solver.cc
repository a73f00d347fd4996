#include "engine/line/line_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/environment/airy_kernels.h"

namespace fps::engine {

LineSolver::LineSolver(const LineModel& model, const FluidField* fluid, const TopMotionSource* top,
                       LoadSchedule schedule)
    : model_(model), fluid_(fluid), top_(top), schedule_(schedule) {
  const int nn = model_.num_nodes();
  FPS_DEMAND(nn >= 3, "line '" << model_.name << "' needs at least 2 elements, has " << nn - 1);
  num_free_ = nn - 2;
  for (auto* vec : {&x_, &v_, &uf_, &af_, &g_, &in_}) vec->assign(nn, Vec3::Zero());
  tension_.assign(nn - 1, 0.0);
  for (double w : model_.node_weight_N) max_node_weight_ = std::max(max_node_weight_, std::abs(w));
  SetSeabedSmoothing(model_.seabed.smoothing_fraction);
  J_.Resize(num_free_);
  lu_.Reserve(num_free_);
  twisted_.Reserve(num_free_);
  for (auto* vec : {&work_d_, &work_v_, &work_a_, &work_i_, &work_g_, &work_r_})
    vec->setZero(3 * num_free_);
  if (model_.kinematics_interval_s > 0.0) {
    FPS_DEMAND(fluid_ != nullptr && fluid_->SupportsWaveSamples(),
               "line '" << model_.name << "': kinematics_interval_s needs a field with wave samples");
    const double iv = model_.kinematics_interval_s, mx = model_.kinematics_interval_max_s;
    if (mx > iv)  // the depth-adaptive interval, M = mx / iv (a power of two: the loader checks)
      grid_.emplace(iv, static_cast<std::size_t>(nn), *fluid_, static_cast<int>(std::lround(mx / iv)));
    else
      grid_.emplace(iv, static_cast<std::size_t>(nn));
  }
  step_inputs_.resize((nn - 1 + kTrussLanes - 1) / kTrussLanes);
  PackElementProperties();
}

void LineSolver::PackElementProperties() {
  const int ne = model_.num_elements();
  for (int b = 0; b < static_cast<int>(step_inputs_.size()); ++b) {
    TrussBlockStepInputs& in = step_inputs_[b];
    for (int l = 0; l < kTrussLanes; ++l) {
      const ElementProps& p = model_.elements[std::min(b * kTrussLanes + l, ne - 1)];
      in.L0[l] = p.L0;
      in.EA[l] = p.EA;
      in.c_axial[l] = p.c_axial;
      in.mass[l] = p.mass;
      in.wet_weight[l] = p.wet_weight;
      in.drag_n[l] = p.drag_n;
      in.drag_t[l] = p.drag_t;
      in.added_n[l] = p.added_n;
      in.added_t[l] = p.added_t;
      in.displaced[l] = p.displaced;
      in.cable[l] = !p.compression && !allow_compression_ ? 1.0 : 0.0;
    }
  }
}

void LineSolver::SetAllowCompression(bool allow) {
  allow_compression_ = allow;
  PackElementProperties();
}

namespace {

#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_HAVE_X86_VARIANTS 1
// PackFluid's full block (AVX2): the midpoint values m_j = 0.5 (f_j + f_{j+3}) of four elements,
// j = 3 e + c, are twelve contiguous doubles (three loads at f and at f + 3), then transposed from
// (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3) into the lanes (x0..x3 | y0..y3 | z0..z3) by blends and
// permutes (no gathers: slow on this machine's AMD cores); the same operations per value.
[[gnu::target("avx2")]] inline void PackFourAvx2(const double* f, double* x, double* y, double* z) {
  const __m256d half = _mm256_set1_pd(0.5);
  const __m256d a = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(f), _mm256_loadu_pd(f + 3)));
  const __m256d b = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(f + 4), _mm256_loadu_pd(f + 7)));
  const __m256d c = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(f + 8), _mm256_loadu_pd(f + 11)));
  // x: a0 a3 b2 c1; y: a1 b0 b3 c2; z: a2 b1 c0 c3.
  const __m256d tx = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b0100), c, 0b0010);  // x0 x3 x2 x1
  const __m256d ty = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b1001), c, 0b0100);  // y1 y0 y3 y2
  const __m256d tz = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b0010), c, 0b1001);  // z2 z1 z0 z3
  _mm256_storeu_pd(x, _mm256_permute4x64_pd(tx, 0b01101100));  // lanes 0 3 2 1
  _mm256_storeu_pd(y, _mm256_permute4x64_pd(ty, 0b10110001));  // lanes 1 0 3 2
  _mm256_storeu_pd(z, _mm256_permute4x64_pd(tz, 0b11000110));  // lanes 2 1 0 3
}
[[gnu::target("avx2")]] void PackFullBlockAvx2(const double* uf, const double* af, TrussBlockStepInputs* in) {
  static_assert(kTrussLanes % 4 == 0);
  for (int l = 0; l < kTrussLanes; l += 4) {
    PackFourAvx2(uf + 3 * l, &in->ufm[0][l], &in->ufm[1][l], &in->ufm[2][l]);
    PackFourAvx2(af + 3 * l, &in->afm[0][l], &in->afm[1][l], &in->afm[2][l]);
  }
}
#endif

}  // namespace

void LineSolver::PackFluid() {
  const int ne = model_.num_elements();
  const double* uf = uf_[0].data();
  const double* af = af_[0].data();
#ifdef FPS_HAVE_X86_VARIANTS
  const bool avx2 = ActiveVectorIsa() != VectorIsa::kBaseline;  // AVX-512F machines have AVX2
#endif
  for (int b = 0; b < static_cast<int>(step_inputs_.size()); ++b) {
    TrussBlockStepInputs& in = step_inputs_[b];
    const int e0 = b * kTrussLanes, last = std::min(kTrussLanes, ne - e0) - 1;
#ifdef FPS_HAVE_X86_VARIANTS
    if (last == kTrussLanes - 1 && avx2) {
      PackFullBlockAvx2(uf + 3 * e0, af + 3 * e0, &in);
      continue;
    }
#endif
    if (last == kTrussLanes - 1) {
      // A full block: the midpoint values m_j = 0.5 (f_j + f_{j+3}) of its elements' components,
      // j = 3 e + c, are contiguous in uf_, af_ (a loop the compiler vectorises), then moved into
      // the lanes; the same operations per value as the general loop below.
      constexpr int kValues = 3 * kTrussLanes;
      const double* u0 = uf + 3 * e0;
      const double* a0 = af + 3 * e0;
      double mu[kValues], ma[kValues];
      for (int j = 0; j < kValues; ++j) {
        mu[j] = 0.5 * (u0[j] + u0[j + 3]);
        ma[j] = 0.5 * (a0[j] + a0[j + 3]);
      }
      for (int l = 0; l < kTrussLanes; ++l)
        for (int c = 0; c < 3; ++c) {
          in.ufm[c][l] = mu[3 * l + c];
          in.afm[c][l] = ma[3 * l + c];
        }
      continue;
    }
    for (int c = 0; c < 3; ++c)
      for (int l = 0; l < kTrussLanes; ++l) {
        const int i1 = 3 * (e0 + std::min(l, last)) + c, i2 = i1 + 3;  // unused lanes repeat the last
        in.ufm[c][l] = 0.5 * (uf[i1] + uf[i2]);
        in.afm[c][l] = 0.5 * (af[i1] + af[i2]);
      }
  }
  fluid_packed_ = true;
}

void LineSolver::SetSeabedSmoothing(double fraction) {
  FPS_DEMAND(fraction >= 0.0 && std::isfinite(fraction), "seabed smoothing fraction " << fraction);
  model_.seabed.smoothing_fraction = fraction;
  // Touchdown smoothing band per node: a fraction of the penetration at which the seabed spring
  // alone carries the node's wet weight (0 for weightless or buoyant nodes: the sharp law).
  const int nn = model_.num_nodes();
  seabed_band_m_.assign(nn, 0.0);
  const int nb = std::min({nn, static_cast<int>(model_.node_contact_m2.size()),
                           static_cast<int>(model_.node_weight_N.size())});
  for (int j = 0; j < nb; ++j) {
    const double kA = model_.seabed.stiffness_Pa_per_m * model_.node_contact_m2[j];
    if (kA > 0.0 && model_.node_weight_N[j] > 0.0) seabed_band_m_[j] = fraction * model_.node_weight_N[j] / kA;
  }
}

void LineSolver::EnableTopCoupling(TangentMode mode) {
  accepted_d_ = accepted_v_ = nullptr;
  top_coupled_ = true;
  tangent_mode_ = mode;
  J_.Resize(num_free_ + 1);
  lu_.Reserve(num_free_ + 1);
  ldlt_.Reserve(num_free_ + 1);
}

void LineSolver::EnableTopSpring(TangentMode mode, double stiffness_N_m) {
  FPS_DEMAND(stiffness_N_m > 0.0 && std::isfinite(stiffness_N_m),
             "line '" << model_.name << "': connection stiffness " << stiffness_N_m);
  EnableTopCoupling(mode);
  top_free_ = true;
  top_spring_N_m_ = stiffness_N_m;
  for (auto* vec : {&work_d_, &work_v_, &work_a_, &work_i_, &work_g_, &work_r_}) vec->setZero(num_dofs());
}

void LineSolver::SetPositions(const std::vector<Vec3>& x) {
  FPS_DEMAND(static_cast<int>(x.size()) == model_.num_nodes(), "positions " << x.size());
  x_ = x;
  for (auto& v : v_) v.setZero();
  top_x_ = x_.back();
  accepted_d_ = accepted_v_ = nullptr;
}

Eigen::VectorXd LineSolver::FreeDofs(const std::vector<Vec3>& nodal) const {
  const int n = num_unknown_nodes();
  Eigen::VectorXd d(3 * n);
  for (int i = 0; i < n; ++i) d.segment<3>(3 * i) = nodal[i + 1];
  return d;
}

FieldScale LineSolver::ScaleAt(double t) const {
  const double r = Ramp(t, schedule_.ramp_s).r;
  return {r, schedule_.ramp_current ? r : 1.0};
}

void LineSolver::UpdateFluid(double t) {
  fluid_->Kinematics(x_, t, ScaleAt(t), uf_, af_);
  fluid_packed_ = false;
}

void LineSolver::PrepareStep(double t_new, const double* d_last, const double* v_last) {
  // Fluid kinematics are frozen over the step, evaluated at the last converged positions at t_{n+1}:
  // summed now, or interpolated from the time grid's samples (KinematicsTimeGrid::EvaluateFused,
  // the bits of Evaluate, vectorised; the velocities v_ predict where the next grid sample is taken).
  // (Nodes 1..nu are contiguous doubles in x_, v_ as in d_last, v_last: one copy each.)
  const int nu = num_unknown_nodes();
  // x_, v_ already hold d_last, v_last when these are the state AcceptStep copied from this solver's
  // own integrator (accepted_d_, accepted_v_): the integrator's next step (and a retry after a cut)
  // starts from that buffer, which it does not write until after this call, and Evaluate no longer
  // writes x_, v_. Skipping the copies saves two cold streams of 3 nu doubles a line-step
  // (docs/performance.md §26); SetCopyStateInPrepareStep(true) copies always (tests).
  if (copy_state_always_ || d_last != accepted_d_ || v_last != accepted_v_ || accepted_d_ == nullptr) {
    std::memcpy(x_[1].data(), d_last, sizeof(double) * 3 * nu);
    std::memcpy(v_[1].data(), v_last, sizeof(double) * 3 * nu);
  }
  if (!top_free_) x_.back() = top_x_;
  if (grid_) {
    grid_->EvaluateFused(*fluid_, x_, v_, t_new, schedule_.ramp_s, schedule_.ramp_current, uf_, af_);
    fluid_packed_ = false;
  } else {
    UpdateFluid(t_new);
  }
  if (!top_coupled_) top_->Evaluate(t_new, &top_x_, &top_v_, &top_a_);
}

bool LineSolver::Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                          double* force, const TangentWeights* w) {
  const int nn = model_.num_nodes();
  const int nu = num_unknown_nodes();
  // The nodes are read where they are and the results written where they go (docs/performance.md
  // §26): node j's position is d[3 (j-1) ..] for the unknown nodes 1..nu, the anchor for node 0 and
  // top_x_ for node nn-1 when the top is prescribed (likewise v / abar with zero and top_v_ / top_a_),
  // and its g and M a go to force / inertia (unknown nodes) or g_, in_ (nodes 0 and nn-1). Before
  // §26 Evaluate copied d, v, abar into x_, v_, abar_ and g_, in_ back out (2.09 evaluations per
  // line-step, 5 arrays of 3 nu doubles each: 37 M of the 3 s case-study copy's 53 M memcpy
  // instructions, and a further pass in Evaluate itself). Only plain copies moved, so the bits are
  // the same (tests/line_evaluate_inplace_test.cc). x_ and v_
  // (positions(), velocities(): the last evaluated state) are brought up to date in AcceptStep; with
  // top coupling the end nodes here too (the top follows the hull in every iteration). Until session
  // 27 the top-coupled Evaluate copied every node (2.9 % of a StC-condensed run, docs §41); nothing
  // reads the inner nodes between evaluations (PrepareStep copies its d_last itself), and the arrays
  // of the last evaluation still hold its state at AcceptStep (NewmarkSystem; StrongCoupling's
  // nested corrections evaluate a line again after moving or restoring it), so the same bits.
  const double* const anchor = model_.anchor.data();
  static constexpr double kZero3[3] = {0.0, 0.0, 0.0};
  const bool top_node_free = top_free_;
  auto node_x = [&](int j) -> const double* {
    return j == 0 ? anchor : (j <= nu ? d + 3 * (j - 1) : top_x_.data());
  };
  auto node_v = [&](int j) -> const double* {
    return j == 0 ? kZero3 : (j <= nu ? v + 3 * (j - 1) : top_v_.data());
  };
  auto node_a = [&](int j) -> const double* {
    return j == 0 ? kZero3 : (j <= nu ? abar + 3 * (j - 1) : top_a_.data());
  };
  auto node_g = [&](int j) -> double* { return j == 0 ? g_[0].data() : (j <= nu ? force + 3 * (j - 1) : g_[nn - 1].data()); };
  auto node_in = [&](int j) -> double* {
    return j == 0 ? in_[0].data() : (j <= nu ? inertia + 3 * (j - 1) : in_[nn - 1].data());
  };
  eval_d_ = d;
  eval_v_ = v;
  if (top_coupled_) {
    x_[0] = model_.anchor;
    v_[0].setZero();
    if (!top_node_free) {
      x_[nn - 1] = top_x_;
      v_[nn - 1] = top_v_;
    }
  }
  if (!fluid_packed_) PackFluid();
  const int nb = J_.size();

  double max_tension = 0.0;
  // The elements in blocks of kTrussLanes (EvaluateTrussBlock: EvaluateTruss vectorised across
  // elements, the same bits), then added in element order exactly as one element at a time into
  // zeroed arrays: each node's g and M a, and each tangent block, receive their contributions in the
  // same order. A node's or block's first contribution is written as 0.0 + c (the bits of adding c to
  // a zero: -0.0 becomes +0.0), so nothing is zeroed first: element e writes node e + 1 and the
  // blocks (e, e), (e-1, e), (e, e-1) first, and adds to node e and block (e-1, e-1), which element
  // e - 1 wrote (node 0 is written by element 0).
  const int ne = nn - 1;
  TrussBlock& blk = block_;
  // A full block reads and writes nodes e0 .. e0 + kTrussLanes; when they are all unknown nodes the
  // pack and the scatter work on d, v, abar and force, inertia directly (node j at 3 (j - 1)).
  // Otherwise (the first block, and a last full block ending at a prescribed top) through stage_:
  // its nodes copied in, packed and scattered there (stage_ node 0 holding node e0's value so far,
  // to which the scatter adds), and the results copied out.
  constexpr int kStageNodes = kTrussLanes + 1;
  double* const sx = stage_.data();
  double* const sv = sx + 3 * kStageNodes;
  double* const sa = sv + 3 * kStageNodes;
  double* const sg = sa + 3 * kStageNodes;
  double* const si = sg + 3 * kStageNodes;
  for (int e0 = 0, bk = 0; e0 < ne; e0 += kTrussLanes, ++bk) {
    const int lanes = std::min(kTrussLanes, ne - e0);
    const bool direct = lanes == kTrussLanes && e0 >= 1 && e0 + kTrussLanes <= nu;
    // The nodes' kinematics: a full block by the vectorised gather; the unused lanes of a partial
    // block repeat its last element.
    if (direct) {
      const int o = 3 * (e0 - 1);
      PackTrussBlockNodes(d + o, v + o, abar + o, 0, &blk);
    } else if (lanes == kTrussLanes) {
      for (int k = 0; k < kStageNodes; ++k) {
        const double *px = node_x(e0 + k), *pv = node_v(e0 + k), *pa = node_a(e0 + k);
        for (int c = 0; c < 3; ++c) sx[3 * k + c] = px[c], sv[3 * k + c] = pv[c], sa[3 * k + c] = pa[c];
      }
      PackTrussBlockNodes(sx, sv, sa, 0, &blk);
    } else {
      for (int l = 0; l < kTrussLanes; ++l) {
        const int e = e0 + std::min(l, lanes - 1);
        const double *x1 = node_x(e), *x2 = node_x(e + 1), *v1 = node_v(e), *v2 = node_v(e + 1);
        const double *a1 = node_a(e), *a2 = node_a(e + 1);
        for (int c = 0; c < 3; ++c) {
          blk.x1[c][l] = x1[c];
          blk.x2[c][l] = x2[c];
          blk.v1[c][l] = v1[c];
          blk.v2[c][l] = v2[c];
          blk.a1[c][l] = a1[c];
          blk.a2[c][l] = a2[c];
        }
      }
    }
    EvaluateTrussBlock(&step_inputs_[bk], &blk, w);
    if (lanes == kTrussLanes && w == nullptr) {  // the residual alone, a full block: vectorised
      if (direct) {
        const int o = 3 * (e0 - 1);
        ScatterTrussBlockNodes(&blk, 0, false, force + o, inertia + o);
      } else {
        const bool first = e0 == 0;
        if (!first) {
          const double *pg = node_g(e0), *pi = node_in(e0);
          for (int c = 0; c < 3; ++c) sg[c] = pg[c], si[c] = pi[c];
        }
        ScatterTrussBlockNodes(&blk, 0, first, sg, si);
        for (int k = 0; k < kStageNodes; ++k) {
          double *pg = node_g(e0 + k), *pi = node_in(e0 + k);
          for (int c = 0; c < 3; ++c) pg[c] = sg[3 * k + c], pi[c] = si[3 * k + c];
        }
      }
      for (int l = 0; l < kTrussLanes; ++l) {
        tension_[e0 + l] = blk.tension[l];
        max_tension = std::max(max_tension, std::abs(blk.tension[l]));
      }
      continue;
    }
    for (int l = 0; l < lanes; ++l) {
      const int e = e0 + l;
      double* g1 = node_g(e);
      double* n1 = node_in(e);
      double* g2 = node_g(e + 1);
      double* n2 = node_in(e + 1);
      if (e == 0) {
        for (int c = 0; c < 3; ++c) {
          g1[c] = 0.0 + blk.g1[c][l];
          n1[c] = 0.0 + blk.i1[c][l];
        }
      } else {
        for (int c = 0; c < 3; ++c) {
          g1[c] += blk.g1[c][l];
          n1[c] += blk.i1[c][l];
        }
      }
      for (int c = 0; c < 3; ++c) {
        g2[c] = 0.0 + blk.g2[c][l];
        n2[c] = 0.0 + blk.i2[c][l];
      }
      tension_[e] = blk.tension[l];
      max_tension = std::max(max_tension, std::abs(blk.tension[l]));
      if (w != nullptr) {
        // Block b = node - 1, valid for 0 <= b < nb (nb = num_free_, or num_free_ + 1 with the top
        // node as the last block in coupled mode).
        const int bi = e - 1, bj = e;
        if (bi >= 0) {
          double* D = J_.diag[bi].data();
          for (int q = 0; q < 9; ++q) D[q] += blk.k00[q][l];
        }
        if (bj < nb) {
          double* D = J_.diag[bj].data();
          for (int q = 0; q < 9; ++q) D[q] = 0.0 + blk.k11[q][l];
          if (bi >= 0) {
            double* U = J_.upper[bi].data();
            double* L = J_.lower[bi].data();
            for (int q = 0; q < 9; ++q) {
              U[q] = 0.0 + blk.k01[q][l];
              L[q] = 0.0 + blk.k10[q][l];
            }
          }
        }
      }
    }
  }
  if (model_.seabed.enabled) {
    // Node by node as before (ascending j), over the three kinds of node with their own pointers:
    // the anchor, the unknown nodes 1..nu (contiguous in d, v, force), and a prescribed top. (A node
    // is in contact unless z >= z_b, as before: a NaN z reaches EvaluateSeabedNode.)
    const double zb = model_.seabed.z_m;
    Mat3 kt;
    auto contact = [&](int j, const double* px, const double* pv, double* pg) {
      kt.setZero();
      const Vec3 xj(px[0], px[1], px[2]), vj(pv[0], pv[1], pv[2]);
      Vec3 gj(pg[0], pg[1], pg[2]);
      EvaluateSeabedNode(model_.seabed, model_.node_contact_m2[j], xj, vj, &gj, w, w != nullptr ? &kt : nullptr,
                         seabed_band_m_[j]);
      pg[0] = gj(0), pg[1] = gj(1), pg[2] = gj(2);
      if (w != nullptr && j >= 1 && j - 1 < nb) J_.diag[j - 1] += kt;
    };
    if (!(anchor[2] >= zb)) contact(0, anchor, kZero3, g_[0].data());
    if (seabed_fn_ != nullptr) {  // EvaluateWithSeabedNormals: f_n given for the nodes below z_b
      for (int j = 1; j <= nu; ++j) {
        const double z = d[3 * j - 1];
        if (z < zb)
          force[3 * j - 1] -= seabed_fn_[j - 1];
        else if (!(z >= zb))  // NaN: as without
          contact(j, d + 3 * (j - 1), v + 3 * (j - 1), force + 3 * (j - 1));
      }
    } else {
      for (int j = 1; j <= nu; ++j)
        if (!(d[3 * j - 1] >= zb)) contact(j, d + 3 * (j - 1), v + 3 * (j - 1), force + 3 * (j - 1));
    }
    for (int j = nu + 1; j < nn; ++j)
      if (!(top_x_.z() >= zb)) contact(j, top_x_.data(), top_v_.data(), g_[j].data());
  }
  if (top_node_free) {
    // top_g(), top_inertia() read g_, in_ at the top node, an unknown node here (its values are in
    // force, inertia): G before the connection force below, as before.
    const double *pg = force + 3 * (nu - 1), *pi = inertia + 3 * (nu - 1);
    g_[nn - 1] = Vec3(pg[0], pg[1], pg[2]);
    in_[nn - 1] = Vec3(pi[0], pi[1], pi[2]);
  }
  if (top_free_) {
    // Connection element: a linear 3-DOF spring from the hull's fairlead point x_f (top_x_) to the
    // top node x_t. Internal force on the top node k_c (x_t - x_f) (G convention), so the hull feels
    // connection_force() = k_c (x_t - x_f); its tangent block on the top node is k_c I (force_x).
    const double* xt = d + 3 * (nu - 1);  // the top node, the last unknown
    connection_force_ = top_spring_N_m_ * (Vec3(xt[0], xt[1], xt[2]) - top_x_);
    Eigen::Map<Vec3>(force + 3 * (nu - 1)) += connection_force_;
    if (w != nullptr) J_.diag[nb - 1].diagonal().array() += w->force_x * top_spring_N_m_;
  }
  // Residuals are judged against the largest nodal weight, or 0.1 % of the largest tension for
  // weightless lines (a taut string), never below 1 N.
  reference_force_ = std::max({max_node_weight_, 1e-3 * max_tension, 1.0});
  if (w == nullptr) return true;
  switch (tangent_mode_) {
    case TangentMode::kLu: return UsesTwistedLu() ? twisted_.Factorize(J_) : lu_.Factorize(J_);
    case TangentMode::kSymmetricLdlt: SymmetrizeTangent(); return ldlt_.Factorize(J_);
    case TangentMode::kSymmetricAssembleOnly: SymmetrizeTangent(); return true;
  }
  return false;
}

bool LineSolver::EvaluateWithSeabedNormals(const double* d, const double* v, const double* abar, double* inertia,
                                           double* force, const double* seabed_fn) {
  seabed_fn_ = model_.seabed.friction_coefficient > 0.0 ? nullptr : seabed_fn;  // else: Evaluate's own
  const bool ok = Evaluate(d, v, abar, inertia, force, nullptr);
  seabed_fn_ = nullptr;
  return ok;
}

void LineSolver::SymmetrizeTangent() {
  // (J + J^T)/2 blockwise: diagonal blocks symmetrised, A(i+1,i) and A(i,i+1)^T averaged.
  for (auto& d : J_.diag) d = 0.5 * (d + d.transpose()).eval();
  for (std::size_t i = 0; i < J_.lower.size(); ++i) {
    J_.lower[i] = 0.5 * (J_.lower[i] + J_.upper[i].transpose());
    J_.upper[i] = J_.lower[i].transpose();
  }
}

void LineSolver::AcceptStep() { Accept(false); }

void LineSolver::AcceptStepKeepingState() { Accept(true); }

void LineSolver::Accept(bool state_kept) {
  const int nn = model_.num_nodes();
  // positions(), velocities(): the state of the last Evaluate, the accepted one (NewmarkSystem: its
  // arrays are unchanged until AcceptStep).
  if (eval_d_ != nullptr) {
    const int nu = num_unknown_nodes();
    std::memcpy(x_[1].data(), eval_d_, sizeof(double) * 3 * nu);
    std::memcpy(v_[1].data(), eval_v_, sizeof(double) * 3 * nu);
    x_[0] = model_.anchor;
    v_[0].setZero();
    if (!top_free_) {
      x_[nn - 1] = top_x_;
      v_[nn - 1] = top_v_;
    }
  }
  // The accepted state is this solver's integrator's own (WkC, Initialize), or a coupled system's that
  // its driver keeps (AcceptStepKeepingState): PrepareStep may rely on it.
  const bool own = !top_coupled_ && eval_d_ != nullptr && eval_d_ == integrator_.d().data() &&
                   eval_v_ == integrator_.v().data();
  const bool kept = own || (state_kept && eval_d_ != nullptr);
  accepted_d_ = kept ? eval_d_ : nullptr;
  accepted_v_ = kept ? eval_v_ : nullptr;
  eval_d_ = eval_v_ = nullptr;
  top_force_ = top_free_ ? connection_force_ : Vec3(-(in_[nn - 1] + g_[nn - 1]));
  anchor_force_ = -(in_[0] + g_[0]);
}

bool LineSolver::StartDynamics(const NewmarkParams& params, const NewtonSettings& newton, double t0) {
  accepted_d_ = accepted_v_ = nullptr;  // Initialize rewrites the integrator's buffers
  return integrator_.Initialize(this, params, newton, FreeDofs(x_), FreeDofs(v_), t0);
}

LineStaticsResult LineSolver::SolveStatics(const StaticsSpec& spec, double t) {
  FPS_DEMAND(!top_coupled_, "line '" << model_.name << "': statics after EnableTopCoupling/EnableTopSpring");
  accepted_d_ = accepted_v_ = nullptr;  // statics moves x_
  LineStaticsResult out;
  Vec3 tv, ta;
  top_->Evaluate(t, &top_x_, &tv, &ta);
  top_v_.setZero();
  top_a_.setZero();
  for (auto& v : v_) v.setZero();
  const FieldScale full{0.0, schedule_.ramp_current ? Ramp(t, schedule_.ramp_s).r : 1.0};
  TangentWeights w;
  w.force_x = 1.0;
  work_v_.setZero();
  work_a_.setZero();
  const std::vector<Vec3> start = x_;
  // The chords of a coarse mesh laid on the catenary are shorter than its stretched arcs where the
  // line curves (near touchdown), so a cable start shape has elements in compression: clipped, they
  // carry no stiffness and the tangent is singular. Newton therefore iterates with the cable clip
  // off; the equilibrium it reaches is then checked to have no compressed cable element, and if it
  // has one it is re-solved from there with the clip on.
  SetAllowCompression(true);
  Eigen::VectorXd dtry(3 * num_free_);  // statics is outside the time loop: allocation is fine here

  // Round-off floor of the residual: an element force is (EA/L0) times a difference of coordinates
  // of size |x|, so it carries an error ~ eps (EA/L0) |x|. A stiff, finely meshed line far from the
  // origin cannot get below that (chain in 1.25 m elements 760 m out: ~3e-9 of a node weight), so
  // reaching a small multiple of it counts as converged whatever spec.tolerance asks; the positions
  // are then exact to ~kRoundoffFactor eps |x|.
  constexpr double kRoundoffFactor = 16.0;
  double max_axial_stiffness = 0.0, max_coordinate = top_x_.cwiseAbs().maxCoeff();
  for (const auto& e : model_.elements) max_axial_stiffness = std::max(max_axial_stiffness, e.EA / e.L0);
  for (const auto& p : x_) max_coordinate = std::max(max_coordinate, p.cwiseAbs().maxCoeff());
  const double roundoff_N = kRoundoffFactor * std::numeric_limits<double>::epsilon() *
                            max_axial_stiffness * max_coordinate;
  auto small_enough = [&](double rn) {
    return rn <= spec.tolerance || rn * reference_force_ <= roundoff_N;
  };

  // Newton with backtracking on the max-norm of the residual, for one load level.
  // Returns true when the relative residual falls below spec.tolerance.
  auto newton = [&](FieldScale scale, int* iterations) {
    work_d_ = FreeDofs(x_);
    out.residual_history.clear();
    auto residual = [&](const Eigen::VectorXd& d, const TangentWeights* tw) {
      for (int i = 0; i < num_free_; ++i) x_[i + 1] = d.segment<3>(3 * i);
      fluid_->Kinematics(x_, t, scale, uf_, af_);
      fluid_packed_ = false;
      const bool ok = Evaluate(d.data(), work_v_.data(), work_a_.data(), work_i_.data(),
                               work_g_.data(), tw);
      if (!ok) return std::numeric_limits<double>::infinity();
      const double r = work_g_.size() ? work_g_.cwiseAbs().maxCoeff() : 0.0;
      return std::isfinite(r) ? r / reference_force_ : std::numeric_limits<double>::infinity();
    };
    double rn = residual(work_d_, &w);
    for (int it = 0; it < spec.max_iterations; ++it) {
      out.residual_history.push_back(rn);
      out.residual = rn;
      if (!std::isfinite(rn)) return false;
      if (small_enough(rn)) return true;
      ++*iterations;
      work_r_ = -work_g_;
      Solve(work_r_.data());  // the factorisation Evaluate made (top_coupled_ is false here)
      // A cap on the increment keeps a far-from-equilibrium start from throwing nodes across the
      // seabed; 10 m is large against the catenary start's error and small against the line.
      const double inc = work_r_.cwiseAbs().maxCoeff();
      constexpr double kMaxIncrement_m = 10.0;
      if (inc > kMaxIncrement_m) work_r_ *= kMaxIncrement_m / inc;
      double lambda = 1.0, trial = 0.0;
      for (int ls = 0; ls < 12; ++ls, lambda *= 0.5) {
        dtry = work_d_ + lambda * work_r_;
        trial = residual(dtry, nullptr);
        if (trial < rn) break;
      }
      work_d_ += lambda * work_r_;
      rn = residual(work_d_, &w);
    }
    out.residual_history.push_back(rn);
    out.residual = rn;
    return small_enough(rn);
  };

  out.iterations = 0;
  out.load_steps = 1;
  out.converged = newton(full, &out.iterations);
  if (!out.converged && spec.load_steps > 1 && full.current > 0.0) {
    // Load stepping: bring the current in gradually from the start shape.
    x_ = start;
    out.load_steps = spec.load_steps;
    out.converged = true;
    for (int k = 0; k <= spec.load_steps && out.converged; ++k) {
      const FieldScale s{0.0, full.current * k / spec.load_steps};
      out.converged = newton(s, &out.iterations);
    }
  }
  SetAllowCompression(false);
  if (out.converged) {
    bool compressed = false;
    for (int e = 0; e < model_.num_elements(); ++e)
      compressed = compressed || (!model_.elements[e].compression && tension_[e] < 0.0);
    if (compressed) {
      int extra = 0;
      out.converged = newton(full, &extra);
      out.iterations += extra;
    }
    // Without a compressed cable element the clip changes nothing: the forces stand as evaluated.
  }
  Eigen::Index worst = 0;
  if (work_g_.size()) work_g_.cwiseAbs().maxCoeff(&worst);
  out.worst_node = static_cast<int>(worst) / 3 + 1;
  if (!out.converged) {
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "static equilibrium not found: relative residual %.3g at node %d after %d Newton "
                  "iterations",
                  out.residual, out.worst_node, out.iterations);
    out.message = msg;
  }
  AcceptStep();
  for (auto& v : v_) v.setZero();
  return out;
}

}  // namespace fps::engine
